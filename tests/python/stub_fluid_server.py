#!/usr/bin/python3
"""A capsim.v1 fluid server written in Python from protocol/capsim.proto alone: free flow v = v∞(x).

It binds a ZeroMQ ROUTER socket and answers, one frame per Envelope:
  Ping -> Pong(server="capsim-fluid-python-stub", capabilities=["free-flow"])
  Shutdown -> Ack, then exits 0
  FluidSetup (model FREE_FLOW; flow SHEAR, HYPERBOLIC, QUIESCENT, LINEAR, POISEUILLE) -> Ack
  FluidEvaluate -> FluidResult(velocities = v∞(positions))
and every bad request with the Error the contract names: BAD_MESSAGE (several frames, not an
Envelope, no body, a request this server does not handle, oversized), VERSION_MISMATCH,
NO_SESSION, BAD_ARGUMENT (wrong lengths, NaN/Inf, bad indices, BOUNDARY_INTEGRAL asked for, a
session_id over 256 bytes, an enum value the .proto does not name, an out-of-bounds tolerance or
max_iterations), NUMERICAL_FAILURE (a velocity that would not be finite).

    stub_fluid_server.py --bind tcp://127.0.0.1:PORT [--gen-dir DIR]

Prints "listening on ENDPOINT" once bound, and "served BODY=N, ..." (requests per kind) at exit.
"""

import argparse
import math
import os
import signal
import sys
import time

import zmq

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import capsim_client  # noqa: E402  (load_pb: protoc at run time)

NAME = "capsim-fluid-python-stub"
MAX_SESSION_ID_BYTES = 256                      # capsim.proto, "Bounds"
MIN_TOLERANCE, MAX_ITERATIONS = 1e-14, 10000    # explicit FluidOptions bounds (0 = default)


class RequestError(Exception):
    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


class FluidStub:
    def __init__(self, pb, max_message_bytes):
        self.pb = pb
        self.max_message_bytes = max_message_bytes
        self.sessions = {}  # session_id -> (num_nodes, FlowSpec)
        self.counts = {}    # body name -> requests served

    # -- helpers --

    def error(self, code, message, request=None):
        e = self.pb.Envelope(protocol_version=capsim_client.PROTOCOL_VERSION)
        if request is not None:
            e.session_id = request.session_id
            e.request_id = request.request_id
        e.error.code = code
        e.error.message = message
        return e

    def reply_to(self, request):
        return self.pb.Envelope(protocol_version=capsim_client.PROTOCOL_VERSION,
                                session_id=request.session_id, request_id=request.request_id)

    def bad(self, message):
        raise RequestError(self.pb.Error.BAD_ARGUMENT, message)

    def points(self, values, n, what):
        if len(values) != 3 * n:
            self.bad("%s: expected 3 x %d = %d values, got %d" % (what, n, 3 * n, len(values)))
        for i, v in enumerate(values):
            if not math.isfinite(v):
                self.bad("%s: non-finite value %r at index %d" % (what, v, i))
        return values

    def known_enums(self, message, path):
        """BAD_ARGUMENT naming the field if an enum field (nested too) holds an unnamed number."""
        for field, value in message.ListFields():
            name = "%s.%s" % (path, field.name)
            if field.enum_type is not None:
                values = value if field.label == field.LABEL_REPEATED else [value]
                for v in values:
                    if v not in field.enum_type.values_by_number:
                        self.bad("%s: unknown value %d" % (name, v))
            elif field.message_type is not None and field.label != field.LABEL_REPEATED:
                self.known_enums(value, name)

    # -- dispatch --

    def answer(self, frames):
        """frames: the application frames (identity already removed). Returns (reply, shutdown)."""
        pb = self.pb
        if len(frames) != 1:
            return self.error(pb.Error.BAD_MESSAGE, "expected exactly one frame holding one Envelope, got %d"
                              % len(frames)), False
        payload = frames[0]
        if len(payload) > self.max_message_bytes:
            return self.error(pb.Error.BAD_MESSAGE, "message of %d bytes exceeds the limit of %d bytes"
                              % (len(payload), self.max_message_bytes)), False
        request = pb.Envelope()
        try:
            if not payload:
                raise ValueError("empty frame")
            request.ParseFromString(payload)
        except Exception:  # google.protobuf.message.DecodeError and friends
            return self.error(pb.Error.BAD_MESSAGE, "frame of %d bytes is not a serialized capsim.v1.Envelope"
                              % len(payload)), False
        if request.protocol_version != capsim_client.PROTOCOL_VERSION:
            return self.error(pb.Error.VERSION_MISMATCH, "client speaks protocol version %d, this server speaks %d"
                              % (request.protocol_version, capsim_client.PROTOCOL_VERSION), request), False
        body = request.WhichOneof("body")
        self.counts[body] = self.counts.get(body, 0) + 1
        try:
            if len(request.session_id.encode()) > MAX_SESSION_ID_BYTES:
                self.bad("session_id of %d bytes is longer than the limit of %d bytes"
                         % (len(request.session_id.encode()), MAX_SESSION_ID_BYTES))
            if body == "ping":
                r = self.reply_to(request)
                r.pong.protocol_version = capsim_client.PROTOCOL_VERSION
                r.pong.server = NAME
                r.pong.capabilities.append("free-flow")
                return r, False
            if body == "shutdown":
                r = self.reply_to(request)
                r.ack.SetInParent()
                return r, True
            if body == "fluid_setup":
                return self.setup(request), False
            if body == "fluid_evaluate":
                return self.evaluate(request), False
            if body is None:
                return self.error(pb.Error.BAD_MESSAGE, "envelope has no body", request), False
            return self.error(pb.Error.BAD_MESSAGE, "the fluid server does not handle '%s' requests" % body,
                              request), False
        except RequestError as e:
            return self.error(e.code, str(e), request), False
        except Exception as e:  # a bug here: say so, keep serving
            return self.error(pb.Error.INTERNAL, "internal error: %r" % e, request), False

    def setup(self, request):
        pb = self.pb
        s = request.fluid_setup
        if not request.session_id:
            self.bad("session_id must not be empty")
        self.known_enums(s, "fluid_setup")
        o = s.options
        if o.tolerance != 0 and not (MIN_TOLERANCE <= o.tolerance < 1):
            self.bad("fluid_setup.options.tolerance = %r: must be 0 or in [%g, 1)" % (o.tolerance, MIN_TOLERANCE))
        if o.max_iterations > MAX_ITERATIONS:
            self.bad("fluid_setup.options.max_iterations = %d: must be 0 or at most %d"
                     % (o.max_iterations, MAX_ITERATIONS))
        if s.model != pb.FREE_FLOW:
            self.bad("this Python stub only runs model FREE_FLOW, got %s" % pb.FluidModel.Name(s.model))
        m = s.mesh
        if m.order not in (1, 2):
            self.bad("mesh.order must be 1 or 2, got %d" % m.order)
        if not m.reference_positions or len(m.reference_positions) % 3:
            self.bad("mesh.reference_positions: length %d is not a positive multiple of 3"
                     % len(m.reference_positions))
        n = len(m.reference_positions) // 3
        self.points(m.reference_positions, n, "mesh.reference_positions")
        per = 3 if m.order == 1 else 6
        if not m.triangles or len(m.triangles) % per:
            self.bad("mesh.triangles: length %d is not a positive multiple of %d" % (len(m.triangles), per))
        for i, idx in enumerate(m.triangles):
            if idx >= n:
                self.bad("mesh.triangles: index %d of element %d is out of range (mesh has %d nodes)"
                         % (idx, i // per, n))
        f = s.flow
        K = pb.FlowSpec
        if f.kind == K.LINEAR:
            if len(f.gradient) != 9:
                self.bad("flow.gradient: expected 9 values, got %d" % len(f.gradient))
            self.points(f.gradient, 3, "flow.gradient")
            tr = f.gradient[0] + f.gradient[4] + f.gradient[8]
            if abs(tr) > 1e-12 * max(1.0, max(abs(g) for g in f.gradient)):
                self.bad("flow.gradient must be traceless, trace = %g" % tr)
        elif f.kind == K.POISEUILLE:
            if not (f.tube_radius > 0 and math.isfinite(f.tube_radius)) or not math.isfinite(f.centerline_velocity):
                self.bad("flow.tube_radius must be > 0 and flow.centerline_velocity finite")
        elif f.kind not in (K.SHEAR, K.HYPERBOLIC, K.QUIESCENT):
            self.bad("unknown flow kind %d" % f.kind)
        lam = f.viscosity_ratio or 1.0
        if not (lam > 0 and math.isfinite(lam)):
            self.bad("flow.viscosity_ratio must be > 0, got %r" % lam)
        flow = K()
        flow.CopyFrom(f)
        self.sessions[request.session_id] = (n, flow)  # re-sending a setup replaces it
        r = self.reply_to(request)
        r.ack.SetInParent()
        return r

    def evaluate(self, request):
        pb = self.pb
        if request.session_id not in self.sessions:
            raise RequestError(pb.Error.NO_SESSION, "no FluidSetup for session '%s'" % request.session_id)
        n, flow = self.sessions[request.session_id]
        ev = request.fluid_evaluate
        if not math.isfinite(ev.time):
            self.bad("time is not finite")
        X = self.points(ev.positions, n, "positions")
        self.points(ev.loads, n, "loads")
        if len(ev.warm_start):
            self.points(ev.warm_start, n, "warm_start")
        t0 = time.perf_counter()
        K = pb.FlowSpec
        if flow.kind == K.POISEUILLE:
            U, R2 = flow.centerline_velocity, flow.tube_radius ** 2
            v = []
            for i in range(0, len(X), 3):
                v += [U * (1 - (X[i + 1] ** 2 + X[i + 2] ** 2) / R2), 0.0, 0.0]
        else:
            v = capsim_client.background_velocity(flow.kind, X, list(flow.gradient))
        for i, vi in enumerate(v):
            if not math.isfinite(vi):
                raise RequestError(pb.Error.NUMERICAL_FAILURE, "the reply would carry a non-finite value %r in "
                                   "fluid_result.velocities[%d]" % (vi, i))
        r = self.reply_to(request)
        r.fluid_result.velocities.extend(v)
        r.fluid_result.compute_seconds = time.perf_counter() - t0
        return r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bind", default="tcp://127.0.0.1:5555")
    ap.add_argument("--gen-dir", help="where protoc writes capsim_pb2.py (default: $CAPSIM_PY_GEN_DIR or temp)")
    ap.add_argument("--max-message-mb", type=float, default=512)
    a = ap.parse_args(argv)
    pb = capsim_client.load_pb(a.gen_dir)
    stub = FluidStub(pb, int(a.max_message_mb * 1024 * 1024))

    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    ctx = zmq.Context()
    sock = ctx.socket(zmq.ROUTER)
    sock.setsockopt(zmq.LINGER, 1000)
    sock.bind(a.bind)
    print("listening on %s" % sock.getsockopt_string(zmq.LAST_ENDPOINT), flush=True)
    while not stop:
        if not sock.poll(200, zmq.POLLIN):
            continue
        identity, *frames = sock.recv_multipart()  # ZeroMQ's identity frame, then the payload
        reply, shutdown = stub.answer(frames)
        sock.send_multipart([identity, reply.SerializeToString()])
        if shutdown:
            break
    print("served %s" % ", ".join("%s=%d" % kv for kv in sorted(stub.counts.items(), key=str)), flush=True)
    sock.close()  # linger lets the last Ack go out
    ctx.term()
    return 0


if __name__ == "__main__":
    sys.exit(main())
