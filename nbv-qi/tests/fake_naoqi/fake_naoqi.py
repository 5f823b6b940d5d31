#!/usr/bin/env python3
"""A fake NAOqi for the nbv qi client tests, served by the real libqi.

Usage: fake_naoqi.py PORT [TLS_PORT CERT_PEM KEY_PEM]

Listens on tcp://127.0.0.1:PORT only (standalone: it hosts its own
ServiceDirectory), prints "READY <port>" on stdout once every service is
registered, then serves until killed.

With TLS_PORT, CERT_PEM and KEY_PEM it also serves tcps://127.0.0.1:TLS_PORT
the way NAOqi 2.9 does on 9503: libqi's Python bindings cannot give its own
tcps:// listener a certificate, so Python's ssl module (OpenSSL) terminates
TLS there and forwards the bytes to libqi's tcp://127.0.0.1:PORT. READY is
printed once both listen.

Services:
  ALMotion        the methods nbv uses, with NAOqi's signatures; records every
                  call (not the queries robotIsWakeUp); integrates odometry
                  from moveTo and setFootSteps.
  ALRobotPosture  goToPosture (recorded), getPosture, getPostureFamily.
  FakeNaoqi       calls() -> JSON list of [service, method, args]; reset();
                  inject(method, kind, skip): a fault (fall, refuse, freeze,
                  crash) on a later call of a recorded method.
  QiTest          echo methods for every value kind, fixed values in both
                  directions, overloads, a remote error, a slow method and a
                  method that makes the process exit mid-call.
"""
import asyncio
import json
import math
import os
import ssl
import sys
import threading
import time

import qi

CALLS = []
LOCK = threading.Lock()
# Injected faults: method name -> [kind, calls to let through first]
FAULTS = {}
FROZEN = threading.Event()
POSTURE = {"family": "Crouching"}


def gate():
    """A frozen server answers nothing (until the test kills it)."""
    if FROZEN.is_set():
        time.sleep(120)


def record(service, method, *args):
    gate()
    with LOCK:
        CALLS.append([service, method, [plain(a) for a in args]])
        fault = FAULTS.get(method)
        if fault is None:
            return
        if fault[1] > 0:
            fault[1] -= 1
            return
        del FAULTS[method]
    kind = fault[0]
    if kind == "fall":
        # the robot ends on the ground; the error text need not say "fall"
        POSTURE["family"] = "LyingBelly"
        raise RuntimeError("ALMotion.%s: move task aborted" % method)
    if kind == "refuse":
        raise RuntimeError("ALMotion.%s: the command was refused by the collision protection" % method)
    if kind == "freeze":
        FROZEN.set()
        gate()
    if kind == "crash":
        sys.stdout.flush()
        os._exit(3)


def plain(v):
    """Python value as JSON-friendly data (tuples become lists)."""
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, dict):
        return {str(k): plain(x) for k, x in v.items()}
    if isinstance(v, (bytes, bytearray)):
        return list(v)
    return v


BODY = [
    "HeadYaw", "HeadPitch",
    "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand",
    "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    "RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
    "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw", "RHand",
]
HALF_SEPARATION = 0.05  # feet centres at +-HipOffsetY from the robot frame


def compose(a, b):
    """Pose a (x, y, theta) followed by the relative motion b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    t = a[2] + b[2]
    t = math.atan2(math.sin(t), math.cos(t))
    return [a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], t]


@qi.multiThreaded()
class ALMotion:
    def __init__(self):
        self.angles = {n: 0.0 for n in BODY}
        self.awake = False
        self.reset_odometry()

    def reset_odometry(self):
        self.pose = [0.0, 0.0, 0.0]
        self.lfoot = [0.0, HALF_SEPARATION, 0.0]
        self.rfoot = [0.0, -HALF_SEPARATION, 0.0]

    def _names(self, names):
        if isinstance(names, str):
            return list(BODY) if names == "Body" else [names]
        return list(names)

    def _set_pose(self, pose):
        self.pose = pose
        c, s = math.cos(pose[2]), math.sin(pose[2])
        self.lfoot = [pose[0] - s * HALF_SEPARATION, pose[1] + c * HALF_SEPARATION, pose[2]]
        self.rfoot = [pose[0] + s * HALF_SEPARATION, pose[1] - c * HALF_SEPARATION, pose[2]]

    @qi.bind(qi.Void, [])
    def wakeUp(self):
        record("ALMotion", "wakeUp")
        self.awake = True

    @qi.bind(qi.Void, [])
    def rest(self):
        record("ALMotion", "rest")
        self.awake = False

    @qi.bind(qi.Bool, [])
    def robotIsWakeUp(self):
        gate()
        return self.awake

    @qi.bind(qi.Void, [])
    def stopMove(self):
        record("ALMotion", "stopMove")

    @qi.bind(qi.Void, [])
    def killMove(self):
        record("ALMotion", "killMove")

    @qi.bind(qi.Void, [qi.Dynamic, qi.Dynamic, qi.Dynamic, qi.Bool])
    def angleInterpolation(self, names, angles, times, is_absolute):
        record("ALMotion", "angleInterpolation", names, angles, times, is_absolute)
        names = self._names(names)
        if not isinstance(angles, (list, tuple)):
            angles = [angles]
        if not isinstance(times, (list, tuple)):
            times = [times]
        if len(angles) != len(names) or len(times) != len(names):
            raise RuntimeError("ALMotion.angleInterpolation: %d names, %d angle lists, %d time lists"
                               % (len(names), len(angles), len(times)))
        for n, a, t in zip(names, angles, times):
            if n not in self.angles:
                raise RuntimeError("ALMotion.angleInterpolation: unknown joint %r" % n)
            a = a if isinstance(a, (list, tuple)) else [a]
            t = t if isinstance(t, (list, tuple)) else [t]
            if len(a) != len(t) or not a:
                raise RuntimeError("ALMotion.angleInterpolation: %s has %d angles and %d times"
                                   % (n, len(a), len(t)))
            if any(t2 <= t1 for t1, t2 in zip(t, t[1:])) or t[0] <= 0:
                raise RuntimeError("ALMotion.angleInterpolation: times of %s must increase from > 0" % n)
            self.angles[n] = float(a[-1]) if is_absolute else self.angles[n] + float(a[-1])

    @qi.bind(qi.Void, [qi.Float, qi.Float, qi.Float])
    def moveTo(self, x, y, theta):
        record("ALMotion", "moveTo", x, y, theta)
        self._set_pose(compose(self.pose, [x, y, theta]))

    @qi.bind(qi.Void, [qi.Float, qi.Float, qi.Float, qi.Dynamic], methodName="moveTo")
    def moveToWithConfig(self, x, y, theta, config):
        record("ALMotion", "moveTo", x, y, theta, config)
        self._set_pose(compose(self.pose, [x, y, theta]))

    @qi.bind(qi.Void, [qi.Dynamic, qi.Dynamic, qi.Dynamic, qi.Bool])
    def setFootSteps(self, legs, steps, times, clear_existing):
        """Each step places the named foot relative to the other (support) foot."""
        record("ALMotion", "setFootSteps", legs, steps, times, clear_existing)
        if isinstance(legs, str):
            legs = [legs]
        if len(legs) != len(steps) or len(legs) != len(times):
            raise RuntimeError("ALMotion.setFootSteps: %d legs, %d steps, %d times"
                               % (len(legs), len(steps), len(times)))
        for leg, step in zip(legs, steps):
            if len(step) != 3:
                raise RuntimeError("ALMotion.setFootSteps: a step is [x, y, theta]")
            if leg == "LLeg":
                self.lfoot = compose(self.rfoot, step)
            elif leg == "RLeg":
                self.rfoot = compose(self.lfoot, step)
            else:
                raise RuntimeError("ALMotion.setFootSteps: leg must be LLeg or RLeg, not %r" % leg)
            lt, rt = self.lfoot[2], self.rfoot[2]
            mid_t = math.atan2(math.sin(lt) + math.sin(rt), math.cos(lt) + math.cos(rt))
            self.pose = [(self.lfoot[0] + self.rfoot[0]) / 2, (self.lfoot[1] + self.rfoot[1]) / 2, mid_t]

    @qi.bind(qi.Void, [])
    def waitUntilMoveIsFinished(self):
        record("ALMotion", "waitUntilMoveIsFinished")

    @qi.bind(qi.List(qi.Float), [qi.Dynamic, qi.Bool])
    def getAngles(self, names, use_sensors):
        record("ALMotion", "getAngles", names, use_sensors)
        out = []
        for n in self._names(names):
            if n not in self.angles:
                raise RuntimeError("ALMotion.getAngles: unknown joint %r" % n)
            out.append(self.angles[n])
        return out

    @qi.bind(qi.List(qi.Float), [qi.Bool])
    def getRobotPosition(self, use_sensors):
        record("ALMotion", "getRobotPosition", use_sensors)
        return list(self.pose)

    @qi.bind(qi.List(qi.Float), [qi.String, qi.Int32, qi.Bool])
    def getPosition(self, name, frame, use_sensors):
        record("ALMotion", "getPosition", name, frame, use_sensors)
        if frame not in (0, 1, 2):
            raise RuntimeError("ALMotion.getPosition: frame must be 0, 1 or 2")
        z = {"Torso": 0.333, "Head": 0.46, "CameraTop": 0.52}.get(name, 0.0)
        if frame == 0:
            return [0.0, 0.0, z - 0.333, 0.0, 0.0, 0.0]
        return [self.pose[0], self.pose[1], z, 0.0, 0.0, self.pose[2]]

    @qi.bind(qi.Void, [qi.Bool])
    def wbEnable(self, on):
        record("ALMotion", "wbEnable", on)

    @qi.bind(qi.Void, [qi.String, qi.String])
    def wbFootState(self, state, support):
        record("ALMotion", "wbFootState", state, support)

    @qi.bind(qi.Void, [qi.Bool, qi.String])
    def wbEnableBalanceConstraint(self, on, support):
        record("ALMotion", "wbEnableBalanceConstraint", on, support)

    @qi.bind(qi.Void, [qi.String, qi.Bool])
    def wbEnableEffectorControl(self, effector, on):
        record("ALMotion", "wbEnableEffectorControl", effector, on)

    @qi.bind(qi.Void, [qi.String, qi.Dynamic])
    def wbSetEffectorControl(self, effector, target):
        record("ALMotion", "wbSetEffectorControl", effector, target)


@qi.multiThreaded()
class ALRobotPosture:
    def __init__(self):
        self.posture = "Crouch"

    FAMILIES = {"StandInit": "Standing", "Stand": "Standing", "StandZero": "Standing",
                "Crouch": "Crouching", "Sit": "Sitting", "SitRelax": "Sitting",
                "LyingBelly": "LyingBelly", "LyingBack": "LyingBack"}

    @qi.bind(qi.Bool, [qi.String, qi.Float])
    def goToPosture(self, name, speed):
        record("ALRobotPosture", "goToPosture", name, speed)
        if name not in self.FAMILIES:
            return False
        self.posture = name
        POSTURE["family"] = self.FAMILIES[name]
        return True

    @qi.bind(qi.String, [])
    def getPosture(self):
        gate()
        return self.posture

    @qi.bind(qi.String, [])
    def getPostureFamily(self):
        gate()
        return POSTURE["family"]


class FakeNaoqi:
    def __init__(self, motion):
        self.motion = motion

    @qi.bind(qi.String, [])
    def calls(self):
        with LOCK:
            return json.dumps(CALLS)

    @qi.bind(qi.Void, [])
    def reset(self):
        with LOCK:
            del CALLS[:]
            FAULTS.clear()
        POSTURE["family"] = "Crouching"
        self.motion.reset_odometry()

    @qi.bind(qi.Void, [qi.String, qi.String, qi.Int32])
    def inject(self, method, kind, skip):
        """The call of `method` after `skip` more fails as `kind`: "fall"
        (error, posture family LyingBelly), "refuse" (error), "freeze" (that
        call and every later one never answer) or "crash" (the process exits)."""
        if kind not in ("fall", "refuse", "freeze", "crash"):
            raise RuntimeError("FakeNaoqi.inject: unknown fault %r" % kind)
        with LOCK:
            FAULTS[method] = [kind, skip]


class Pinger:
    @qi.bind(qi.String, [qi.String])
    def ping(self, s):
        return "pong " + s


CONSTANTS_SIG = "(bcCwWiIlLfdsr[i]{si}(is)+i+s[[d]])"
CONSTANTS = (True, -128, 255, -32768, 65535, -2147483648, 4294967295,
             -9223372036854775808, 9223372036854775807, 0.5, -2.25, "naö",
             b"\x00\x01\xfe\xff", [1, -2, 3], {"a": 1, "b": -2}, (7, "seven"),
             42, None, [[1.5], [], [2.5, 3.5]])


def ident(sig):
    return qi.bind(sig, [sig])(lambda self, x: x)


@qi.multiThreaded()
class QiTest:
    echoBool = ident("b")
    echoInt8 = ident("c")
    echoUInt8 = ident("C")
    echoInt16 = ident("w")
    echoUInt16 = ident("W")
    echoInt32 = ident("i")
    echoUInt32 = ident("I")
    echoInt64 = ident("l")
    echoUInt64 = ident("L")
    echoFloat = ident("f")
    echoDouble = ident("d")
    echoString = ident("s")
    echoRaw = ident("r")
    echoListInt = ident("[i]")
    echoListString = ident("[s]")
    echoMap = ident("{si}")
    echoMapIntList = ident("{i[d]}")
    echoTuple = ident("(isd)")
    echoStruct = ident("(sI)<Pair,name,count>")
    echoDynamic = ident("m")
    echoOptional = ident("+i")
    echoOptionalString = ident("+s")
    echoNested = ident("[{s(i[f])}]")

    def __init__(self):
        self.pinger = Pinger()

    @qi.bind(qi.Void, [])
    def nothing(self):
        return None

    @qi.bind(CONSTANTS_SIG, [])
    def constants(self):
        return CONSTANTS

    @qi.bind(qi.String, [CONSTANTS_SIG])
    def checkConstants(self, v):
        """"" when the client sent exactly CONSTANTS, else what differs."""
        got = plain(v)
        want = plain(CONSTANTS)
        if len(got) != len(want):
            return "length %d != %d" % (len(got), len(want))
        bad = ["field %d: got %r, want %r" % (i, g, w) for i, (g, w) in enumerate(zip(got, want)) if g != w]
        return "; ".join(bad)

    @qi.bind(qi.String, [qi.Dynamic])
    def typeOfDynamic(self, v):
        return type(v).__name__

    @qi.bind(qi.Int32, [qi.Int32, qi.Int32], methodName="add")
    def add2(self, a, b):
        return a + b

    @qi.bind(qi.Int32, [qi.Int32, qi.Int32, qi.Int32], methodName="add")
    def add3(self, a, b, c):
        return a + b + c

    @qi.bind(qi.String, [qi.String, qi.String], methodName="add")
    def addStrings(self, a, b):
        return a + b

    @qi.bind(qi.Void, [qi.String])
    def fail(self, message):
        raise RuntimeError(message)

    @qi.bind(qi.Double, [qi.Double])
    def sleep(self, seconds):
        time.sleep(min(seconds, 30.0))
        return seconds

    @qi.bind(qi.Void, [qi.Double])
    def crash(self, delay):
        """Exits the whole process after `delay` seconds, never replying."""
        time.sleep(min(delay, 10.0))
        sys.stdout.flush()
        os._exit(3)

    @qi.bind(qi.Object, [])
    def getObject(self):
        return self.pinger

    @qi.bind(qi.Int32, [])
    def pid(self):
        return os.getpid()


def start_tls_front(tls_port, cert, key, backend_port):
    """TLS on tls_port (cert/key PEM files), forwarding to libqi on backend_port.

    One asyncio loop in a daemon thread: asyncio drives OpenSSL through
    memory BIOs, so no SSL object is used from two threads at once.
    """
    ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
    ctx.load_cert_chain(cert, key)
    ready = threading.Event()
    failure = []

    async def pump(reader, writer):
        try:
            while True:
                data = await reader.read(65536)
                if not data:
                    break
                writer.write(data)
                await writer.drain()
        except (ConnectionError, ssl.SSLError, OSError):
            pass
        finally:
            try:
                writer.close()
            except (ConnectionError, ssl.SSLError, OSError):
                pass

    async def handle(reader, writer):
        try:
            back_r, back_w = await asyncio.open_connection("127.0.0.1", backend_port)
        except OSError:
            writer.close()
            return
        await asyncio.gather(pump(reader, back_w), pump(back_r, writer))

    def run():
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            loop.run_until_complete(
                asyncio.start_server(handle, "127.0.0.1", tls_port, ssl=ctx))
        except OSError as e:
            failure.append(e)
            ready.set()
            return
        ready.set()
        loop.run_forever()

    threading.Thread(target=run, daemon=True).start()
    ready.wait(30)
    if failure or not ready.is_set():
        raise RuntimeError("TLS front on port %d did not start: %r" % (tls_port, failure))


def main():
    port = int(sys.argv[1])
    app = qi.Application(["fake_naoqi", "--qi-listen-url=tcp://127.0.0.1:%d" % port, "--qi-standalone"])
    app.start()
    motion = ALMotion()
    app.session.registerService("ALMotion", motion)
    app.session.registerService("ALRobotPosture", ALRobotPosture())
    app.session.registerService("FakeNaoqi", FakeNaoqi(motion))
    app.session.registerService("QiTest", QiTest())
    if len(sys.argv) >= 5:
        start_tls_front(int(sys.argv[2]), sys.argv[3], sys.argv[4], port)
    print("READY %d" % port, flush=True)
    app.run()


if __name__ == "__main__":
    main()
