#!/usr/bin/python3
"""A Python client for the capsim.v1 wire protocol, built from protocol/capsim.proto alone.

This module is both a small library (used by the Python tests) and a command-line tool.
The Protobuf code is generated at run time with `protoc --python_out=GENDIR -Iprotocol
protocol/capsim.proto`; nothing generated is committed. GENDIR is, in order of preference,
the `gen_dir` argument of load_pb(), $CAPSIM_PY_GEN_DIR, or a fresh temporary folder.

Requirements: Debian's python3-zmq and python3-protobuf (run with /usr/bin/python3), protoc.

Library:
    pb = load_pb()
    c = Client("tcp://127.0.0.1:5555")
    c.ping()                                   -> Pong
    X, T = icosphere(1)
    c.fluid_setup("s1", X, T, flow=pb.FlowSpec.SHEAR, model=pb.FREE_FLOW)
    c.fluid_evaluate("s1", 0.0, X, [0.0] * len(X))   -> FluidResult
    c.shell_setup("s2", X, T, physics=pb.SPRINGS, capillary=0.1)
    c.shell_evaluate("s2", 0.0, X)             -> ShellResult
    c.raw([b"bytes", b"more frames"])          -> Envelope (whatever the server answers)

Any reply carrying Error raises ServerError (with .code, .message, .envelope) unless
check=False is passed; a request that is not answered in time raises TimeoutError.

Command line:
    capsim_client.py --endpoint tcp://127.0.0.1:5555 ping
    capsim_client.py --endpoint EP fluid [--flow shear] [--subdivisions 1]
    capsim_client.py --endpoint EP shell [--physics springs] [--subdivisions 1]
    capsim_client.py --endpoint EP raw HEX [HEX ...]    (one hex string per frame)
    capsim_client.py --endpoint EP shutdown
"""

import argparse
import itertools
import math
import os
import subprocess
import sys
import tempfile

import zmq

PROTOCOL_VERSION = 1
_HERE = os.path.dirname(os.path.abspath(__file__))
_pb = None


def source_dir():
    """The project's source tree: $CAPSIM_SOURCE_DIR, or two levels above this file."""
    return os.environ.get("CAPSIM_SOURCE_DIR") or os.path.normpath(os.path.join(_HERE, "..", ".."))


def load_pb(gen_dir=None, proto_dir=None):
    """Run protoc on protocol/capsim.proto into gen_dir and import the generated capsim_pb2."""
    global _pb
    if _pb is not None:
        return _pb
    proto_dir = proto_dir or os.path.join(source_dir(), "protocol")
    gen_dir = gen_dir or os.environ.get("CAPSIM_PY_GEN_DIR") or tempfile.mkdtemp(prefix="capsim_pb_")
    os.makedirs(gen_dir, exist_ok=True)
    protoc = os.environ.get("PROTOC", "protoc")
    subprocess.run([protoc, "--python_out=" + gen_dir, "-I" + proto_dir,
                    os.path.join(proto_dir, "capsim.proto")], check=True, timeout=60)
    if gen_dir not in sys.path:
        sys.path.insert(0, gen_dir)
    import capsim_pb2  # noqa: E402  (generated just above)
    _pb = capsim_pb2
    return _pb


class ServerError(Exception):
    """The server answered with an Error envelope."""

    def __init__(self, envelope):
        pb = load_pb()
        self.envelope = envelope
        self.code = envelope.error.code
        self.code_name = pb.Error.Code.Name(self.code)
        self.message = envelope.error.message
        super().__init__("%s: %s" % (self.code_name, self.message))


# ---- meshes -----------------------------------------------------------------------------

def icosahedron():
    """The 12 vertices on the unit sphere and 20 triangles, counter-clockwise seen from outside."""
    phi = (1 + 5 ** 0.5) / 2
    V = []
    for a, b in itertools.product((-1.0, 1.0), repeat=2):
        V += [(0.0, a, b * phi), (a, b * phi, 0.0), (b * phi, 0.0, a)]
    r = math.sqrt(1 + phi * phi)
    V = [tuple(c / r for c in v) for v in V]
    edge = 2 / r
    near = lambda i, j: abs(math.dist(V[i], V[j]) - edge) < 1e-9  # noqa: E731
    T = []
    for i, j, k in itertools.combinations(range(12), 3):
        if near(i, j) and near(j, k) and near(k, i):
            T.append(_outward(V, (i, j, k)))
    assert len(T) == 20
    return V, T


def _outward(V, t):
    i, j, k = t
    a = [V[j][c] - V[i][c] for c in range(3)]
    b = [V[k][c] - V[i][c] for c in range(3)]
    n = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    centroid = [(V[i][c] + V[j][c] + V[k][c]) / 3 for c in range(3)]
    return (i, j, k) if sum(n[c] * centroid[c] for c in range(3)) > 0 else (i, k, j)


def icosphere(subdivisions=1):
    """Unit icosphere: each subdivision splits every triangle in four and projects the new
    mid-edge nodes onto the sphere; orientation (CCW from outside) is kept.

    Returns (positions, triangles) as flat node-major lists, ready for the wire."""
    V, T = icosahedron()
    V = [list(v) for v in V]
    for _ in range(subdivisions):
        mid = {}

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = [(V[a][c] + V[b][c]) / 2 for c in range(3)]
                n = math.sqrt(sum(x * x for x in p))
                V.append([x / n for x in p])
                mid[key] = len(V) - 1
            return mid[key]

        T2 = []
        for a, b, c in T:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            T2 += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        T = T2
    return [x for v in V for x in v], [i for t in T for i in t]


def background_velocity(kind, X, gradient=None):
    """v∞ at node-major positions X for the FlowSpec kinds SHEAR, HYPERBOLIC, QUIESCENT, LINEAR."""
    pb = load_pb()
    K = pb.FlowSpec
    out = []
    for i in range(0, len(X), 3):
        x, y, z = X[i], X[i + 1], X[i + 2]
        if kind == K.SHEAR:
            out += [y, 0.0, 0.0]
        elif kind == K.HYPERBOLIC:
            out += [x, -y, 0.0]
        elif kind == K.QUIESCENT:
            out += [0.0, 0.0, 0.0]
        elif kind == K.LINEAR:
            A = gradient
            out += [A[3 * r] * x + A[3 * r + 1] * y + A[3 * r + 2] * z for r in range(3)]
        else:
            raise ValueError("no closed form here for flow kind %d" % kind)
    return out


# ---- client -----------------------------------------------------------------------------

class Client:
    """DEALER client: one frame per Envelope, request_id matching, reconnect after a timeout."""

    def __init__(self, endpoint, timeout_ms=10000, context=None, curve_server_key=None, curve_secret_key=None):
        """curve_server_key, curve_secret_key: Z85 keys (bytes) to connect with CURVE."""
        self.pb = load_pb()
        self.endpoint = endpoint
        self.curve = (curve_server_key, curve_secret_key) if curve_server_key else None
        self.timeout_ms = timeout_ms
        self.context = context or zmq.Context.instance()
        self.next_id = 1
        self.socket = None
        self._connect()

    def _connect(self):
        if self.socket is not None:
            self.socket.close(linger=0)
        self.socket = self.context.socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        if self.curve:
            self.socket.curve_serverkey = self.curve[0]
            self.socket.curve_publickey = zmq.curve_public(self.curve[1])
            self.socket.curve_secretkey = self.curve[1]
        self.socket.connect(self.endpoint)

    def close(self):
        if self.socket is not None:
            self.socket.close(linger=0)
            self.socket = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _receive(self, timeout_ms=None):
        """One reply: returns the list of frames; raises TimeoutError (and reconnects)."""
        if not self.socket.poll(timeout_ms or self.timeout_ms, zmq.POLLIN):
            self._connect()  # lazy pirate: drop whatever the old socket had queued
            raise TimeoutError("no reply from %s within %d ms" % (self.endpoint, timeout_ms or self.timeout_ms))
        return self.socket.recv_multipart()

    def raw(self, frames, timeout_ms=None):
        """Send arbitrary frames (bytes) as one multipart message; return the parsed reply Envelope."""
        self.socket.send_multipart([bytes(f) for f in frames])
        reply = self._receive(timeout_ms)
        if len(reply) != 1:
            raise AssertionError("reply of %d frames; the contract says exactly one" % len(reply))
        return self.pb.Envelope.FromString(reply[0])

    def envelope(self, session_id="", version=PROTOCOL_VERSION, **body):
        """Build an Envelope with a fresh request_id; body: exactly one field=message."""
        (name, msg), = body.items()
        e = self.pb.Envelope(protocol_version=version, session_id=session_id, request_id=self.next_id)
        self.next_id += 1
        getattr(e, name).CopyFrom(msg)
        return e

    def call(self, envelope, check=True, timeout_ms=None):
        """Send one Envelope; return the reply with the same request_id (stale replies are skipped)."""
        self.socket.send(envelope.SerializeToString())
        while True:
            r = self.raw_reply(timeout_ms)
            if r.request_id == envelope.request_id:
                break
        if r.session_id != envelope.session_id:
            raise AssertionError("reply session_id %r != request's %r" % (r.session_id, envelope.session_id))
        if check and r.HasField("error"):
            raise ServerError(r)
        return r

    def raw_reply(self, timeout_ms=None):
        reply = self._receive(timeout_ms)
        if len(reply) != 1:
            raise AssertionError("reply of %d frames; the contract says exactly one" % len(reply))
        return self.pb.Envelope.FromString(reply[0])

    def request(self, session_id="", check=True, version=PROTOCOL_VERSION, timeout_ms=None, **body):
        return self.call(self.envelope(session_id, version, **body), check, timeout_ms)

    # -- messages --

    def ping(self, timeout_ms=None):
        return self.request(ping=self.pb.Ping(), timeout_ms=timeout_ms).pong

    def shutdown(self):
        return self.request(shutdown=self.pb.Shutdown())

    def mesh(self, positions, triangles, order=1):
        return self.pb.Mesh(order=order, reference_positions=positions, triangles=triangles)

    def fluid_setup(self, session_id, positions, triangles, flow=None, model=None, viscosity_ratio=1.0,
                    gradient=None, check=True):
        pb = self.pb
        fs = pb.FlowSpec(kind=pb.FlowSpec.SHEAR if flow is None else flow, viscosity_ratio=viscosity_ratio)
        if gradient is not None:
            fs.gradient.extend(gradient)
        setup = pb.FluidSetup(mesh=self.mesh(positions, triangles), flow=fs,
                              model=pb.FREE_FLOW if model is None else model)
        return self.request(session_id, check=check, fluid_setup=setup)

    def fluid_evaluate(self, session_id, time, positions, loads, check=True):
        ev = self.pb.FluidEvaluate(time=time, positions=positions, loads=loads)
        r = self.request(session_id, check=check, fluid_evaluate=ev)
        return r.fluid_result if check else r

    def shell_setup(self, session_id, positions, triangles, physics=None, capillary=0.1, check=True):
        pb = self.pb
        wall = pb.WallSpec(model=pb.WallSpec.MEMBRANE, law=pb.WallSpec.NEO_HOOKEAN, capillary=capillary)
        setup = pb.ShellSetup(mesh=self.mesh(positions, triangles), wall=wall,
                              physics=pb.SPRINGS if physics is None else physics)
        return self.request(session_id, check=check, shell_setup=setup)

    def shell_evaluate(self, session_id, time, positions, state=(), check=True):
        ev = self.pb.ShellEvaluate(time=time, positions=positions, state=list(state))
        r = self.request(session_id, check=check, shell_evaluate=ev)
        return r.shell_result if check else r


# ---- command line ---------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description="capsim.v1 Python client")
    ap.add_argument("--endpoint", required=True, help="tcp://HOST:PORT or ipc://PATH")
    ap.add_argument("--gen-dir", help="where protoc writes capsim_pb2.py (default: temp dir)")
    ap.add_argument("--timeout-ms", type=int, default=10000)
    ap.add_argument("--session", default="py-cli")
    ap.add_argument("--curve-server-key", help="file with the server's CURVE public key (capsim keygen)")
    ap.add_argument("--curve-secret", help="file with this client's CURVE secret key")
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("ping")
    sub.add_parser("shutdown")
    f = sub.add_parser("fluid", help="FluidSetup (FREE_FLOW) + FluidEvaluate on an icosphere")
    f.add_argument("--flow", default="shear", choices=["shear", "hyperbolic", "quiescent"])
    f.add_argument("--model", default="free-flow", choices=["free-flow", "boundary-integral"])
    f.add_argument("--subdivisions", type=int, default=1)
    s = sub.add_parser("shell", help="ShellSetup + ShellEvaluate at the reference positions")
    s.add_argument("--physics", default="springs", choices=["springs", "zero-load", "finite-element"])
    s.add_argument("--capillary", type=float, default=0.1)
    s.add_argument("--subdivisions", type=int, default=1)
    r = sub.add_parser("raw", help="send frames given as hex strings, print the reply")
    r.add_argument("frames", nargs="+")
    a = ap.parse_args(argv)

    pb = load_pb(a.gen_dir)
    def key(path):
        return open(path, "rb").read().strip() if path else None
    with Client(a.endpoint, a.timeout_ms, curve_server_key=key(a.curve_server_key),
                curve_secret_key=key(a.curve_secret)) as c:
        try:
            if a.cmd == "ping":
                print(c.ping())
            elif a.cmd == "shutdown":
                print(c.shutdown())
            elif a.cmd == "fluid":
                X, T = icosphere(a.subdivisions)
                kind = pb.FlowSpec.Kind.Value(a.flow.upper())
                model = pb.FREE_FLOW if a.model == "free-flow" else pb.BOUNDARY_INTEGRAL
                c.fluid_setup(a.session, X, T, flow=kind, model=model)
                res = c.fluid_evaluate(a.session, 0.0, X, [0.0] * len(X))
                print("nodes %d, iterations %d, residual %g, compute %.3g s" %
                      (len(X) // 3, res.iterations, res.residual, res.compute_seconds))
                for i in range(min(4, len(X) // 3)):
                    print("  x=(% .4f % .4f % .4f)  v=(% .4f % .4f % .4f)" % (tuple(X[3 * i:3 * i + 3]) +
                                                                          tuple(res.velocities[3 * i:3 * i + 3])))
            elif a.cmd == "shell":
                X, T = icosphere(a.subdivisions)
                phys = {"springs": pb.SPRINGS, "zero-load": pb.ZERO_LOAD, "finite-element": pb.FINITE_ELEMENT}
                c.shell_setup(a.session, X, T, physics=phys[a.physics], capillary=a.capillary)
                res = c.shell_evaluate(a.session, 0.0, X)
                print("nodes %d, energy %g, max |q| %g, tensions [%g, %g]" %
                      (len(X) // 3, res.energy, max(abs(q) for q in res.loads), res.tension_min, res.tension_max))
            elif a.cmd == "raw":
                print(c.raw([bytes.fromhex(h) for h in a.frames]))
        except ServerError as e:
            print("error: %s" % e, file=sys.stderr)
            return 1
        except TimeoutError as e:
            print("timeout: %s" % e, file=sys.stderr)
            return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
