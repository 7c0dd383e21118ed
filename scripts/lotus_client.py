#!/usr/bin/env python3
"""A client of `lotus serve` (docs/serve-protocol.md): synchronous, Debian's python3 packages only
(python3-websockets, python3-msgpack, python3-numpy).

    from lotus_client import LotusClient
    with LotusClient("ws://127.0.0.1:8765") as client:
        print(client.metadata())
        with client.start("pick up the black bowl") as session:
            out = session.step({"agentview_rgb": image, "joint_states": joints})
            out["action"], out["skill"], out["skill_changed"]

    python3 scripts/lotus_client.py metadata --url ws://127.0.0.1:8765

Arrays travel in openpi's msgpack-numpy layout, so openpi's client helpers read our messages too.
"""

import argparse
import asyncio
import itertools
import json
import sys

import msgpack
import numpy as np
import websockets


class LotusServerError(Exception):
    """The server refused a request (its "error" message), or the connection is gone."""


class LotusConnectionClosed(LotusServerError):
    """The connection closed (server stopped, message over its size limit: close code 1009, ...)."""


def _pack_default(obj):
    # openpi's layout: bytes keys (msgpack bin), dtype as numpy's dtype.str, raw C-order bytes.
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "VOcMmSU":
            raise TypeError(f"lotus_client: arrays of dtype {obj.dtype} cannot be sent")
        if obj.dtype.byteorder == ">":
            obj = obj.astype(obj.dtype.newbyteorder("<"))
        return {b"__ndarray__": True, b"data": obj.tobytes(), b"dtype": obj.dtype.str, b"shape": list(obj.shape)}
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"lotus_client: cannot send a {type(obj).__name__}")


def _field(obj, key):
    return obj[key.encode()] if key.encode() in obj else obj[key]


def _unpack_hook(obj):
    # Arrays come with bin keys (openpi's layout); str keys are read as well.
    if b"__ndarray__" in obj or "__ndarray__" in obj:
        data, dtype, shape = (_field(obj, k) for k in ("data", "dtype", "shape"))
        return np.frombuffer(data, dtype=np.dtype(dtype)).reshape(shape).copy()
    return obj


def packb(message):
    """A message (dict, numpy arrays inside) as msgpack bytes."""
    return msgpack.packb(message, default=_pack_default, use_bin_type=True)


def unpackb(data):
    """msgpack bytes as a message, arrays as numpy arrays."""
    return msgpack.unpackb(data, object_hook=_unpack_hook, raw=False)


class Session:
    """One episode stream of one task; its steps are answered by the server's policy."""

    def __init__(self, client, session, task):
        self._client = client
        self.id = session  # the server's session number
        self.task = task  # what the server says of the task: {"name": .., "language": ..}

    def step(self, obs):
        """One observation (dict of numpy arrays) -> dict(action=np.ndarray (7,), skill=int, skill_changed=bool)."""
        obs = {k: np.asarray(v) for k, v in obs.items()}
        r = self._client._call({"type": "step", "session": self.id, "obs": obs})
        return {"action": r["action"], "skill": r["skill"], "skill_changed": r["skill_changed"]}

    def reset(self):
        """Starts a new episode."""
        self._client._call({"type": "reset", "session": self.id})

    def close(self):
        self._client._call({"type": "close", "session": self.id})

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if not self._client.closed:
            self.close()


class LotusClient:
    """A connection to a `lotus serve` server. Every method blocks until the reply comes (or `timeout` s pass)."""

    def __init__(self, url="ws://127.0.0.1:8765", timeout=60.0, max_message_bytes=64 << 20):
        self.url = url
        self.timeout = timeout
        self._ids = itertools.count(1)
        self._loop = asyncio.new_event_loop()

        async def connect():
            # Made inside our loop (websockets 10 takes the loop current when connect() is called).
            # No keepalive pings: the loop runs only during calls, so their pongs could not be awaited.
            return await websockets.connect(url, max_size=max_message_bytes, compression=None, ping_interval=None)

        try:
            self._ws = self._run(connect())
        except (OSError, asyncio.TimeoutError, websockets.exceptions.WebSocketException) as e:
            self._loop.close()
            raise LotusConnectionClosed(f"cannot connect to {url}: {e}") from e

    @property
    def closed(self):
        return self._loop.is_closed()

    def metadata(self):
        """What the server serves (its policy's run, tasks, observation keys and shapes)."""
        return self._call({"type": "metadata"})["metadata"]

    def start(self, task):
        """A new session of a task, by name or instruction."""
        r = self._call({"type": "start", "task": task})
        return Session(self, r["session"], r["task"])

    def step_many(self, steps):
        """Steps of several sessions at once: [(session, obs), ...] -> [dict(action, skill, skill_changed), ...]
        in the same order. Every request is sent before any reply is read, so the server answers them in
        one batched forward pass (the environments of a vectorised env, e.g. LIBERO's 20 evaluation envs).
        Raises LotusServerError for the first refused step, after every reply has come."""
        requests = []
        for session, obs in steps:
            sid = session.id if isinstance(session, Session) else session
            requests.append({"type": "step", "session": sid, "obs": {k: np.asarray(v) for k, v in obs.items()}})
        out = []
        for r in self._exchange(requests):
            if not r.get("ok"):
                raise LotusServerError(r.get("error", "error reply without a message"))
            out.append({"action": r["action"], "skill": r["skill"], "skill_changed": r["skill_changed"]})
        return out

    def close(self):
        """Closes the connection; the server closes its sessions."""
        if self.closed:
            return
        try:
            self._run(self._ws.close())
        finally:
            self._loop.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _run(self, coroutine):
        return self._loop.run_until_complete(asyncio.wait_for(coroutine, self.timeout))

    def _call(self, request):
        reply = self._exchange([request])[0]
        if not reply.get("ok"):
            raise LotusServerError(reply.get("error", "error reply without a message"))
        return reply

    def _exchange(self, requests):
        """Sends the requests (numbered here), then reads until each has its reply; the replies in request
        order. One trip through the event loop for all of them (entering the loop costs more than a step)."""
        if self.closed:
            raise LotusConnectionClosed("the client is closed")
        requests = [dict(r, id=next(self._ids)) for r in requests]
        ids = [r["id"] for r in requests]

        async def exchange():
            for r in requests:
                await self._ws.send(packb(r))
            replies = {}
            while len(replies) < len(ids):
                reply = await self._ws.recv()
                if isinstance(reply, str):
                    raise LotusServerError("the server sent a text frame")
                reply = unpackb(reply)
                if isinstance(reply, dict) and reply.get("id") in ids:
                    replies[reply["id"]] = reply
            return [replies[i] for i in ids]

        try:
            return self._run(exchange())
        except websockets.exceptions.ConnectionClosed as e:
            raise LotusConnectionClosed(f"connection to {self.url} closed: code {e.code} {e.reason}".rstrip()) from e
        except asyncio.TimeoutError as e:
            raise LotusServerError(f"no reply from {self.url} within {self.timeout} s") from e


def main(argv=None):
    parser = argparse.ArgumentParser(description="Talk to a `lotus serve` server.")
    sub = parser.add_subparsers(dest="command", required=True)
    meta = sub.add_parser("metadata", help="print the server's metadata as JSON")
    meta.add_argument("--url", default="ws://127.0.0.1:8765")
    args = parser.parse_args(argv)
    try:
        with LotusClient(args.url) as client:
            print(json.dumps(client.metadata(), indent=2))
    except LotusServerError as e:
        print(f"lotus_client: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
