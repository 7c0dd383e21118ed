// Child processes: start a program (searched on PATH), its output captured or appended to a log file,
// and wait for it. Used by `lotus grid` (its runs, Slurm's sbatch / squeue / sacct).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace lotus::process {

// Whether `program` is found on PATH (or is an executable path).
bool on_path(const std::string& program);

struct Captured {
  int status = 0;  // exit status; 128 + N for a child ended by signal N
  std::string out, err;
};

// Runs argv[0] (PATH searched) with argv, stdin from /dev/null, and waits: stdout and stderr are
// captured. Throws lotus::Error when the program cannot be started (naming it).
Captured capture(const std::vector<std::string>& argv);

// Starts argv[0] (PATH searched) with stdin from /dev/null and stdout + stderr appended to `log`
// (created, with its folder). Returns the child's pid; throws lotus::Error when it cannot start.
pid_t start_logged(const std::vector<std::string>& argv, const std::filesystem::path& log);

// Waits for `pid`; its exit status (128 + N for a child ended by signal N).
int wait_for(pid_t pid);
// Waits for any child; returns its pid and sets *status (as wait_for). -1 when there is none.
pid_t wait_any(int* status);

// Whether process `pid` exists on this machine.
bool alive(pid_t pid);

// The command line as a shell would take it back (each word single-quoted where needed).
std::string shell_quote(const std::vector<std::string>& argv);
std::string shell_quote(const std::string& word);

}  // namespace lotus::process
