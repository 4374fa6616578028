"""The robot side's safety contract of docs/bridge.md: the watchdog's fallback ladder (repeat,
hold, damp, disabled), the clamps of position, velocity and torque, the clean and emergency
stops. The same rules as the Rust crate sot-bridge's `safety` module, so that both bridges
behave alike; a robot enforces them whatever its controller sends."""

IDLE, ACTIVE, REPEAT, HOLD, DAMP, DISABLED = range(6)
RUNG_NAMES = ("idle", "active", "repeat", "hold", "damp", "disabled")


class Safety:
    """`limits[i] = (q_min, q_max, v_max, tau_max)`; `watchdog = (repeat, hold, damp)` periods;
    gains per joint for the hold PD and the damping."""

    def __init__(self, limits, watchdog, hold_kp, hold_kd, damp_kd):
        self.limits = limits
        self.repeat, self.hold_len, self.damp_len = watchdog
        self.hold_kp, self.hold_kd, self.damp_kd = hold_kp, hold_kd, damp_kd
        n = len(limits)
        self.rung = IDLE
        self.cause = None  # "watchdog", "clean_stop", "estop"
        self.missed = 0
        self.in_rung = 0
        self.fresh = False
        self.last = [(0.0, 0.0, 0.0, 0.0, 0.0)] * n  # (tau, q_ref, v_ref, kp, kd)
        self.hold_q = [0.0] * n
        self.clamps = {"position": 0, "velocity": 0, "torque": 0}
        self.late = 0
        self.ignored = 0
        self.missed_total = 0
        self.transitions = []  # (tick, from, to, cause)

    def start(self, q):
        """Enters `active`, holding `q` with the hold gains until the first command."""
        self.last = [(0.0, qi, 0.0, self.hold_kp[i], self.hold_kd[i]) for i, qi in enumerate(q)]
        self.missed = 0
        self.cause = None
        self._enter(0, ACTIVE)

    def commanded(self):
        return self.rung in (ACTIVE, REPEAT) and self.cause is None

    def offer(self, tick, rows, current_tick):
        """Offers a decoded command answering state `tick`; returns whether it was taken."""
        if not self.commanded():
            self.ignored += 1
            return False
        if tick < current_tick:
            self.late += 1
            return False
        if tick > current_tick or len(rows) != len(self.limits):
            self.ignored += 1
            return False
        taken = []
        for (tau, q_ref, v_ref, kp, kd), (q_min, q_max, v_max, _) in zip(rows, self.limits):
            q_c = min(max(q_ref, q_min), q_max)
            v_c = min(max(v_ref, -v_max), v_max)
            servoed = kp > 0.0 or kd > 0.0
            self.clamps["position"] += servoed and q_c != q_ref
            self.clamps["velocity"] += servoed and v_c != v_ref
            taken.append((tau, q_c, v_c, kp, kd))
        self.last = taken
        self.fresh = True
        return True

    def settle(self, tick, q):
        """Once per period, after the period's command had its chance: moves down the ladder."""
        fresh, self.fresh = self.fresh, False
        if self.rung in (IDLE, DISABLED):
            return
        if self.rung in (ACTIVE, REPEAT):
            if fresh:
                self.missed = 0
                if self.rung != ACTIVE:
                    self._enter(tick, ACTIVE)
                return
            self.missed += 1
            self.missed_total += 1
            if self.missed <= self.repeat:
                if self.rung != REPEAT:
                    self._enter(tick, REPEAT)
            else:
                self.cause = "watchdog"
                self._fall_to(tick, HOLD, q)
            return
        self.in_rung += 1
        length = self.hold_len if self.rung == HOLD else self.damp_len
        if self.in_rung >= length:
            self._fall_to(tick, DAMP if self.rung == HOLD else DISABLED, q)

    def stop(self, tick, q):
        if self.rung in (ACTIVE, REPEAT):
            self.cause = "clean_stop"
            self._fall_to(tick, HOLD, q)

    def estop(self, tick, q):
        if self.rung not in (DAMP, DISABLED):
            self.cause = "estop"
            self._fall_to(tick, DAMP, q)

    def _fall_to(self, tick, rung, q):
        if rung == HOLD and self.hold_len == 0:
            rung = DAMP
        if rung == DAMP and self.damp_len == 0:
            rung = DISABLED
        if rung == HOLD:
            self.hold_q = list(q)
        self._enter(tick, rung)

    def _enter(self, tick, rung):
        self.transitions.append((tick, self.rung, rung, self.cause))
        self.rung = rung
        self.in_rung = 0

    def torque(self, q, v, out, damping, elapsed=0.0):
        """The joint torques of this servo step, `elapsed` s into the period (at most one period:
        a servoed joint tracks `q_ref + v_ref * elapsed`), clamped to the limits, split in two: `out`, the
        part to apply as a force, and `damping`, a viscous coefficient (N m s/rad) for the
        simulator to integrate implicitly, so that a stiff PD on a light link stays stable. A real
        robot applies `out[i] - damping[i] * v[i]`."""
        commanded = self.rung in (ACTIVE, REPEAT)
        for i, (q_min, q_max, v_max, tau_max) in enumerate(self.limits):
            if self.rung in (IDLE, DISABLED):
                t, c = 0.0, 0.0
            elif commanded:
                tau, q_ref, v_ref, kp, kd = self.last[i]
                t, c = tau + kp * (q_ref + v_ref * elapsed - q[i]) + kd * v_ref, kd
            elif self.rung == HOLD:
                t, c = self.hold_kp[i] * (self.hold_q[i] - q[i]), self.hold_kd[i]
            else:
                t, c = 0.0, self.damp_kd[i]
            if commanded and abs(v[i]) > v_max:
                t, c = 0.0, self.damp_kd[i]
                self.clamps["velocity"] += 1
            total = t - c * v[i]
            if commanded and ((q[i] > q_max and total > 0.0) or (q[i] < q_min and total < 0.0)):
                t, c, total = 0.0, 0.0, 0.0
                self.clamps["position"] += 1
            if abs(total) > tau_max:
                t, c = min(max(total, -tau_max), tau_max), 0.0
                self.clamps["torque"] += 1
            out[i] = t if abs(t) < float("inf") else 0.0
            damping[i] = c if abs(c) < float("inf") else 0.0
