"""The TCC problem exported by `tcc-solver export`, rebuilt in CasADi (SX).

Everything here mirrors one Rust source, formula for formula:

- kinematics: `assist_model::kinematics` (joint chain, `t_world_parent · t_parent_joint · motion(q)`,
  frames `t_world_joint · t_joint_frame`), `assist_model::com` (whole-body centre of mass);
- object poses: `assist_tcc::state::apply_step` (`p = p0 + δp`, `R = exp(δθ)·R0`), here with one
  fixed chart around the initial guess instead of a new chart per iteration;
- rows: `assist_tcc::rows` (`evaluate_block`), constancies `g(x_i) − g(x_j)`;
- cost: `assist_tcc::cost` (c₁: motion + joint-limit barrier) and `assist_ergonomics::objectives`
  (c₂: posture with the limit-violation penalty, static effort, spine loading).

The model data comes from the export (our own model, impairments applied); `check_pinocchio`
compares the CasADi kinematics against Pinocchio parsing the URDFs independently.
"""
import math

import casadi as ca
import numpy as np

INF = float("inf")


def lo_of(v):
    return -INF if v is None else v


def hi_of(v):
    return INF if v is None else v


def mat(r):
    return np.array(r, dtype=float).reshape(3, 3)


def skew(w):
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]),
        ca.horzcat(w[2], 0, -w[0]),
        ca.horzcat(-w[1], w[0], 0),
    )


def rot_axis(axis, q):
    """Rotation by q about a unit axis (Rodrigues, as nalgebra's from_axis_angle)."""
    k = np.array(axis, dtype=float)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return ca.DM.eye(3) + ca.sin(q) * ca.DM(K) + (1 - ca.cos(q)) * ca.DM(K @ K)


def exp_so3(w):
    """exp([w]×), smooth at 0 (Taylor branch below θ² = 1e-8; the other branch evaluated at a safe θ)."""
    t2 = ca.dot(w, w)
    small = t2 < 1e-8
    ts = ca.sqrt(ca.if_else(small, 1.0, t2))
    a = ca.if_else(small, 1 - t2 / 6, ca.sin(ts) / ts)
    b = ca.if_else(small, 0.5 - t2 / 24, (1 - ca.cos(ts)) / (ts * ts))
    K = skew(w)
    return ca.DM.eye(3) + a * K + b * (K @ K)


def log_so3(R):
    """Rotation vector of a rotation matrix (numpy; angle < π)."""
    c = max(-1.0, min(1.0, (np.trace(R) - 1) / 2))
    th = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-9:
        return 0.5 * v
    return th / (2 * math.sin(th)) * v


class Kin:
    """Forward kinematics of one model at one keyframe: joint placements, axes, frames, CoM."""

    def __init__(self, model, q, base_R, base_p):
        self.model = model
        self.base = (base_R, base_p)
        self.T = []  # (R, p) per joint
        self.axis_world = []
        for j, jt in enumerate(model["joints"]):
            Rp, pp = self.base if jt["parent"] is None else self.T[jt["parent"]]
            R0, p0 = mat(jt["t_parent_joint"]["R"]), np.array(jt["t_parent_joint"]["p"])
            R = Rp @ ca.DM(R0)
            p = pp + Rp @ ca.DM(p0)
            a = np.array(jt["axis"], dtype=float)
            if jt["kind"] == "revolute":
                R = R @ rot_axis(a, q[j])
            else:
                p = p + R @ ca.DM(a) * q[j]
            self.T.append((R, p))
            self.axis_world.append(R @ ca.DM(a))
        self._com = None

    def frame(self, f):
        fr = self.model["frames"][f]
        R0, p0 = mat(fr["t_joint_frame"]["R"]), np.array(fr["t_joint_frame"]["p"])
        Rp, pp = self.base if fr["parent"] is None else self.T[fr["parent"]]
        return Rp @ ca.DM(R0), pp + Rp @ ca.DM(p0)

    def com(self):
        if self._com is None:
            m = self.model
            rb = m["root_body"]
            mom = rb["mass_kg"] * (self.base[1] + self.base[0] @ ca.DM(rb["com_m"]))
            mass = rb["mass_kg"]
            for jt, (R, p) in zip(m["joints"], self.T):
                mom = mom + jt["mass_kg"] * (p + R @ ca.DM(jt["com_m"]))
                mass += jt["mass_kg"]
            self._com = mom / mass if mass > 0 else self.base[1]
        return self._com

    def ancestors(self, f):
        out, k = [], self.model["frames"][f]["parent"]
        while k is not None:
            out.append(k)
            k = self.model["joints"][k]["parent"]
        return out

    def load_torques(self, f, force):
        """τ_j = −(a_j × (p − o_j))·F (revolute), −a_j·F (prismatic) for the ancestors of frame f."""
        _, p = self.frame(f)
        F = ca.DM(force)
        tau = {}
        for j in self.ancestors(f):
            a = self.axis_world[j]
            if self.model["joints"][j]["kind"] == "revolute":
                tau[j] = -ca.dot(ca.cross(a, p - self.T[j][1]), F)
            else:
                tau[j] = -ca.dot(a, F)
        return tau


class TccNlp:
    """The exported problem as CasADi expressions of the unknowns x (our column order)."""

    def __init__(self, doc):
        self.doc = doc
        self.models = doc["models"]
        self.objects = [o["name"] for o in self.models["objects"]]
        self.n_kf = len(doc["keyframes"])
        self.cols = {}
        for c, col in enumerate(doc["columns"]):
            self.cols[(col["keyframe"], col["body"], col["dim"])] = c
        self.n = len(doc["columns"])
        self.x = ca.SX.sym("x", self.n)
        self._build()

    # -- the state as expressions --------------------------------------------------------
    def _state(self, k):
        st = self.doc["initial_states"][k]
        x = self.x
        hq = [x[self.cols[(k, "human", j)]] if (k, "human", j) in self.cols else v for j, v in enumerate(st["human_q"])]
        rq = [x[self.cols[(k, "robot", j)]] if (k, "robot", j) in self.cols else v for j, v in enumerate(st["robot_q"])]
        objs = []
        for o, name in enumerate(self.objects):
            R0, p0 = mat(st["objects"][o]["R"]), np.array(st["objects"][o]["p"])
            key = (k, f"object:{name}", 0)
            if key in self.cols:
                c = self.cols[key]
                objs.append((exp_so3(x[c + 3:c + 6]) @ ca.DM(R0), ca.DM(p0) + x[c:c + 3]))
            else:
                objs.append((ca.DM(R0), ca.DM(p0)))
        return hq, rq, objs

    def _build(self):
        tr = self.models["t_table_robot"]
        self.human_q, self.kin = [], []
        for k in range(self.n_kf):
            hq, rq, objs = self._state(k)
            self.human_q.append(hq)
            self.kin.append({
                "human": Kin(self.models["human"], hq, ca.DM.eye(3), ca.DM.zeros(3)),
                "robot": Kin(self.models["robot"], rq, ca.DM(mat(tr["R"])), ca.DM(tr["p"])),
                **{f"object:{n}": Kin(self.models["objects"][o]["model"], [], objs[o][0], objs[o][1])
                   for o, n in enumerate(self.objects)},
            })
            self.kin[-1]["_robot_q"] = rq
        self.rows = []  # (block, row index in block, expression)
        for b in self.doc["rows"]:
            ys = self.block(b)
            for r, y in enumerate(ys):
                self.rows.append((b, r, y))
        self.c1, self.c2, self.terms = self.cost()
        cw = self.doc["cost"]
        self.c = cw["w_motion"] * self.c1 + cw["w_ergonomic"] * self.c2

    # -- sites and rows --------------------------------------------------------------------
    def site(self, k, s):
        if s["type"] == "world":
            return ca.DM.eye(3), ca.DM.zeros(3)
        if s["type"] == "human_com":
            return ca.DM.eye(3), self.kin[k]["human"].com()
        R, p = self.kin[k][s["body"]].frame(s["frame"])
        return R, p + R @ ca.DM(s["offset_m"])

    def kind(self, k, row):
        kd = row["kind"]
        if kd == "position":
            (_, pa), (_, pb), (rf, _) = self.site(k, row["a"]), self.site(k, row["b"]), self.site(k, row["frame"])
            y = rf.T @ (pa - pb)
            return [y[i] for i in range(3) if row["axes"][i]]
        if kd == "axis_cosine":
            (ra, _), (rb, _) = self.site(k, row["a"]), self.site(k, row["b"])
            return [ca.dot(ra @ ca.DM(row["axis_a"]), rb @ ca.DM(row["axis_b"]))]
        if kd == "axis_azimuth":
            (ra, _), (rb, _) = self.site(k, row["a"]), self.site(k, row["b"])
            u = rb.T @ (ra @ ca.DM(row["axis_a"]))
            return [ca.atan2(u[1], u[0])]
        if kd == "distance":
            d = self.site(k, row["a"])[1] - self.site(k, row["b"])[1]
            return [ca.fmax(ca.norm_2(d), 1e-12)]
        if kd == "joint":
            q = self.human_q[k] if row["body"] == "human" else self.kin[k]["_robot_q"]
            return [q[row["joint"]]]
        if kd == "balance":
            w = self.models["human"]["total_mass_kg"] * row["gravity_mps2"]
            f = row["cane_force_n"]
            c = self.kin[k]["human"].com()
            tip = self.site(k, row["cane_tip"])[1]
            l, r = self.site(k, row["feet"][0])[1], self.site(k, row["feet"][1])[1]
            cop = (c * w - tip * f) / (w - f) - (l + r) * 0.5
            return [cop[0], cop[1]]
        raise ValueError(f"row kind {kd}")

    def block(self, b):
        row, i, j = b["row"], b["keyframe"], b["other"]
        if row["kind"] == "relative_rotation":
            (rai, _), (rbi, _) = self.site(i, row["a"]), self.site(i, row["b"])
            (raj, _), (rbj, _) = self.site(j, row["a"]), self.site(j, row["b"])
            m = (rbi.T @ rai) @ (rbj.T @ raj).T
            return [0.5 * (m[2, 1] - m[1, 2]), 0.5 * (m[0, 2] - m[2, 0]), 0.5 * (m[1, 0] - m[0, 1])]
        y = self.kind(i, row)
        if j is not None:
            y = [a - c for a, c in zip(y, self.kind(j, row))]
        return y

    # -- the cost --------------------------------------------------------------------------
    def cost(self):
        cw = self.doc["cost"]
        human, robot = self.models["human"], self.models["robot"]
        metric = {key: self.doc["columns"][c]["metric"] for key, c in self.cols.items()}
        parents = [kf["parent"] for kf in self.doc["keyframes"]]
        c1, c2 = 0, 0
        terms = []
        hand = next(i for i, f in enumerate(human["frames"]) if f["name"] == cw["hand_frame"])
        head = next(i for i, f in enumerate(human["frames"]) if f["name"] == cw["head_frame"])
        g = cw["load_gravity_mps2"]
        spine = [next(i for i, jt in enumerate(human["joints"]) if jt["name"] == n) for n in cw["spine_joints"]]
        internal = [i for i, jt in enumerate(human["joints"]) if not jt["floating_base"]]
        pref = cw["preferred_q"]
        wts = cw["weights"]
        for k in range(1, self.n_kf):
            p = parents[k]
            for body, model, q, qp in (("human", human, self.human_q[k], self.human_q[p]),
                                       ("robot", robot, self.kin[k]["_robot_q"], self.kin[p]["_robot_q"])):
                for j in range(len(model["joints"])):
                    key = (k, body, j) if (k, body, j) in self.cols else (p, body, j)
                    if key not in self.cols:
                        continue
                    d = q[j] - qp[j]
                    c1 = c1 + metric[key] * d * d
            for j, jt in enumerate(human["joints"]):
                if (k, "human", j) not in self.cols or jt["lower"] is None or jt["upper"] is None:
                    continue
                half = 0.5 * (jt["upper"] - jt["lower"])
                mid = 0.5 * (jt["upper"] + jt["lower"])
                border = cw["barrier_free_ratio"] * half
                scale = max((1 - cw["barrier_free_ratio"]) * half, 1e-3)
                over = ca.fmax(ca.fabs(self.human_q[k][j] - mid) - border, 0)
                c1 = c1 + cw["w_barrier"] * (over / scale) ** 2
            pk = cw["keyframe_weight"][k]
            if pk == 0:
                terms.append(None)
                continue
            q = self.human_q[k]
            posture = 0
            for j in internal:
                jt = human["joints"][j]
                d = q[j] - pref[j]
                lo, hi = lo_of(jt["lower"]), hi_of(jt["upper"])
                v = (ca.fmax(q[j] - hi, 0) if hi < INF else 0) + (ca.fmin(q[j] - lo, 0) if lo > -INF else 0)
                posture = posture + d * d + cw["limit_violation_weight"] * v * v
            kin = self.kin[k]["human"]
            tau_h = kin.load_torques(hand, [0, 0, -g * cw["hand_load_kg"]])
            tau_s = kin.load_torques(head, [0, 0, -g * cw["head_load_kg"]])
            effort = sum((tau_h[j] ** 2 for j in internal if j in tau_h), ca.SX(0))
            spine_l = sum((tau_s[j] ** 2 for j in spine if j in tau_s), ca.SX(0))
            terms.append((posture, effort, spine_l))
            c2 = c2 + pk * (wts["posture"] * posture + wts["static_effort"] * effort + wts["spine_loading"] * spine_l)
        return c1, c2, terms

    # -- numbers ---------------------------------------------------------------------------
    def x_of_states(self, states):
        """The unknowns of given keyframe states (objects: δ from the initial guess)."""
        x = np.zeros(self.n)
        for (k, body, dim), c in self.cols.items():
            st = states[k]
            if body == "human":
                x[c] = st["human_q"][dim]
            elif body == "robot":
                x[c] = st["robot_q"][dim]
            elif dim == 0:
                o = self.objects.index(body.split(":", 1)[1])
                p0, R0 = np.array(self.doc["initial_states"][k]["objects"][o]["p"]), mat(self.doc["initial_states"][k]["objects"][o]["R"])
                p1, R1 = np.array(st["objects"][o]["p"]), mat(st["objects"][o]["R"])
                x[c:c + 3] = p1 - p0
                x[c + 3:c + 6] = log_so3(R1 @ R0.T)
        return x

    def robot_bounds(self):
        lb, ub = -np.inf * np.ones(self.n), np.inf * np.ones(self.n)
        for (k, body, dim), c in self.cols.items():
            if body == "robot":
                jt = self.models["robot"]["joints"][dim]
                lb[c], ub[c] = lo_of(jt["lower"]), hi_of(jt["upper"])
        return lb, ub


def error_ratio(blocks_rows, y):
    """Largest |clamp(y, lo, hi) − y| / tolerance over every row (as `max_error_ratio`)."""
    worst = 0.0
    for (b, r, _), v in zip(blocks_rows, y):
        lo, hi = lo_of(b["lo"][r]), hi_of(b["hi"][r])
        worst = max(worst, abs(min(max(v, lo), hi) - v) / b["tolerance"])
    return worst
