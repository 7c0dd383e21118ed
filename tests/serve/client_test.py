#!/usr/bin/env python3
"""scripts/lotus_client.py against tests/serve/fake_server (its policy: tests/serve/fake_backend.h).

    /usr/bin/python3 tests/serve/client_test.py build/tests/serve/lotus_serve_fake_server

Exits 77 (ctest: skipped) when python3-websockets or python3-msgpack is missing.
"""

import os
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
try:
    import msgpack
    import numpy as np

    import lotus_client
    from lotus_client import LotusClient, LotusConnectionClosed, LotusServerError
except ImportError as e:
    print(f"client_test: skipped, {e} (scripts/bootstrap --test installs python3-websockets, python3-msgpack)")
    sys.exit(77)

FAKE_SERVER = None  # path, from the command line


def weighted(a):
    flat = a.reshape(-1).astype(np.float64)
    return float((np.arange(1, flat.size + 1) * flat).sum())


def openpi_unpack_array(obj):
    # What openpi's msgpack_numpy.unpack_array does: it looks for bytes keys only.
    if b"__ndarray__" in obj:
        return np.ndarray(buffer=obj[b"data"], dtype=np.dtype(obj[b"dtype"]), shape=obj[b"shape"])
    return obj


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.server = subprocess.Popen(
            [FAKE_SERVER, "3"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        line = cls.server.stdout.readline()
        if not line.strip().isdigit():
            cls.server.kill()
            raise RuntimeError(f"fake_server printed {line!r}: {cls.server.stderr.read()}")
        cls.url = f"ws://127.0.0.1:{int(line)}"

    @classmethod
    def tearDownClass(cls):
        cls.server.stdin.close()  # the fake server stops when its stdin closes
        try:
            cls.server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            cls.server.kill()
            raise

    def test_metadata(self):
        with LotusClient(self.url) as client:
            self.assertEqual(client.metadata(), {"name": "fake", "action_dim": 7, "obs": ["image", "state"]})

    def test_step_round_trip_keeps_arrays_intact(self):
        rng = np.random.default_rng(3)
        image = rng.integers(0, 256, size=(24, 32, 3), dtype=np.uint8)
        state = rng.normal(size=9)
        with LotusClient(self.url) as client:
            with client.start("pick") as session:
                self.assertEqual(session.task, {"name": "pick", "language": "do pick"})
                for n in range(4):
                    out = session.step({"image": image, "state": state})
                    self.assertEqual(out["action"].dtype, np.float64)
                    self.assertEqual(out["action"].shape, (7,))
                    expected = [float(image.sum()), weighted(image), state.sum(), weighted(state), session.id, n, 2]
                    np.testing.assert_allclose(out["action"], expected, rtol=1e-12)
                    self.assertEqual(out["skill"], n % 3)
                    self.assertIs(out["skill_changed"], n % 3 == 0)
                session.reset()
                self.assertEqual(session.step({"state": state})["action"][5], 0)
                # Other dtypes: float32, int32, bool; a non-contiguous view goes in C order.
                view = np.arange(12, dtype=np.int32).reshape(3, 4).T
                out = session.step({"image": view, "state": np.array([True, False, True])})
                self.assertEqual(out["action"][1], weighted(np.ascontiguousarray(view)))
                self.assertEqual(out["action"][2], 2)
                out = session.step({"state": np.array([0.5, 0.25], dtype=np.float32)})
                self.assertEqual(out["action"][2], 0.75)
                # A camera frame of a real size (900 KB) in one message.
                big = rng.integers(0, 256, size=(480, 640, 3), dtype=np.uint8)
                out = session.step({"image": big, "state": state})
                self.assertEqual(out["action"][1], weighted(big))

    def test_error_replies_raise_and_the_connection_goes_on(self):
        with LotusClient(self.url) as client:
            with self.assertRaisesRegex(LotusServerError, "unknown task 'unknown'"):
                client.start("unknown")
            session = client.start("place")
            with self.assertRaisesRegex(LotusServerError, "obs 'state' missing"):
                session.step({"image": np.zeros((2, 2, 3), np.uint8)})
            with self.assertRaisesRegex(LotusServerError, "unknown request type 'fly'"):
                client._call({"type": "fly"})
            with self.assertRaisesRegex(LotusServerError, "unknown session 9999"):
                client._call({"type": "step", "session": 9999, "obs": {}})
            self.assertEqual(session.step({"state": np.ones(3)})["action"][2], 3)
            session.close()
            with self.assertRaisesRegex(LotusServerError, "unknown session"):
                session.step({"state": np.ones(3)})

    def test_two_sessions_keep_their_own_state(self):
        with LotusClient(self.url) as a, LotusClient(self.url) as b:
            sa, sb = a.start("pick"), b.start("place")
            self.assertNotEqual(sa.id, sb.id)
            for n in range(3):
                oa = sa.step({"state": np.full(2, 1.0)})
                if n < 2:
                    ob = sb.step({"state": np.full(2, 2.0)})
                self.assertEqual(list(oa["action"][[2, 4, 5]]), [2.0, sa.id, n])
            self.assertEqual(list(ob["action"][[2, 4, 5]]), [4.0, sb.id, 1])
            # Another connection cannot use a's session.
            with self.assertRaisesRegex(LotusServerError, "another connection"):
                b._call({"type": "reset", "session": sa.id})

    def test_step_many_answers_every_session_in_order(self):
        with LotusClient(self.url) as client:
            a, b = client.start("pick"), client.start("place")
            for n in range(3):
                outs = client.step_many([(b, {"state": np.ones(2)}), (a.id, {"state": np.ones(5)})])
                self.assertEqual([o["action"][2] for o in outs], [2, 5])  # replies in request order
                self.assertEqual([o["action"][4] for o in outs], [b.id, a.id])
                self.assertEqual([o["action"][5] for o in outs], [n, n])
            with self.assertRaisesRegex(LotusServerError, "obs 'state' missing"):
                client.step_many([(a, {"state": np.ones(1)}), (b, {})])
            # Both replies were read: the connection goes on in step.
            self.assertEqual(a.step({"state": np.ones(4)})["action"][2], 4)
            a.close()
            b.close()

    def test_too_many_sessions(self):
        with LotusClient(self.url) as client:  # the fake server was started with max_sessions 3
            sessions = [client.start(f"t{i}") for i in range(3)]
            with self.assertRaisesRegex(LotusServerError, "too many sessions"):
                client.start("t3")
            sessions[0].close()
            client.start("t3")

    def test_str_keys_are_read_and_replies_use_openpi_layout(self):
        # A hand-made request whose array has str keys; the reply decoded as openpi's helpers do.
        with LotusClient(self.url) as client:
            session = client.start("pick")
            state = np.array([1.5, 2.5])
            request = {
                "type": "step",
                "id": "raw",
                "session": session.id,
                "obs": {"state": {"__ndarray__": True, "data": state.tobytes(), "dtype": "<f8", "shape": [2]}},
            }
            client._run(client._ws.send(msgpack.packb(request, use_bin_type=True)))
            reply = msgpack.unpackb(client._run(client._ws.recv()), object_hook=openpi_unpack_array, raw=False)
            self.assertEqual(reply["id"], "raw")
            self.assertTrue(reply["ok"])
            self.assertEqual(reply["action"].dtype, np.float64)
            self.assertEqual(reply["action"][2], 4.0)

    def test_closed_connection_raises(self):
        client = LotusClient(self.url)
        client.close()
        with self.assertRaises(LotusConnectionClosed):
            client.metadata()
        with self.assertRaisesRegex(LotusConnectionClosed, "cannot connect"):
            LotusClient("ws://127.0.0.1:1")

    def test_cli_prints_metadata(self):
        script = os.path.join(os.path.dirname(lotus_client.__file__), "lotus_client.py")
        r = subprocess.run([sys.executable, script, "metadata", "--url", self.url], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('"name": "fake"', r.stdout)


if __name__ == "__main__":
    FAKE_SERVER = sys.argv.pop(1)
    unittest.main()
