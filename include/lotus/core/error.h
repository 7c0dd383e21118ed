// Error types. Every failure a user can cause (bad file, key, value) is a lotus::Error whose
// message names the file/key/value; the `lotus` program prints it and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace lotus {

// A failure caused by input: a file, a config key, a command-line value.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration key or value that is unknown, mistyped or out of range.
class ConfigError : public Error {
 public:
  using Error::Error;
};

}  // namespace lotus
