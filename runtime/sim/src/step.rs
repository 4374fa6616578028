//! One integration step: forward dynamics, contact impulses, semi-implicit Lie-group update.
//!
//! With `h` the step, `M̃ = M + armature + h D` (D: viscous damping and the servo's implicit
//! terms) and `f` the generalised force, the step is
//!
//! ```text
//! v_free = v + h M̃⁻¹ f                      (semi-implicit Euler, implicit damping)
//! v⁺     = v_free + M̃⁻¹ Jᵀ λ                (λ: contact and joint-friction impulses)
//! q⁺     = q ⊕ h v⁺                          (exponential map on the base's SE(3))
//! ```
//!
//! with λ from [`crate::solver`]. Everything works in the preallocated
//! [`crate::simulator::Workspace`]: a step does not allocate.
#![allow(non_snake_case)]

use nalgebra::Vector3;

use crate::solver::{self, Block};
use crate::Simulator;
use sot_backend::{CommandMode, FaultKind};

impl Simulator {
    /// Counts one step; the time is the step count times `h`, so that it does not drift.
    fn advance_clock(&mut self, h: f64) {
        self.steps += 1;
        self.t = self.steps as f64 * h;
    }
}

/// `Σ a_k b_k` over slices of one length, in four interleaved partial sums so that it vectorises.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut sum = [0.0; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in a4.zip(b4) {
        for k in 0..4 {
            sum[k] += x[k] * y[k];
        }
    }
    (sum[0] + sum[1]) + (sum[2] + sum[3]) + tail
}

/// A joint closer than this to a position limit gets a limit row (rad or m).
const LIMIT_MARGIN: f64 = 0.05;

/// The fraction of the friction cone's radius within which a contact's friction counts as at the
/// cone: the point slides, and its friction anchor is dropped.
const ANCHOR_CONE_SLACK: f64 = 1e-6;

impl Simulator {
    /// Integrates one step of `dt` with the command being applied.
    pub fn step(&mut self) {
        let h = self.options.dt;
        self.generalised_force(h);
        if !self.robot.factor() {
            self.faults.record(FaultKind::Factorization);
            self.advance_clock(h);
            return;
        }
        // v⁺ = v + M̃⁻¹ (h f + Jᵀ λ), with one solve once λ is known.
        self.ws.force *= h;
        let m = self.build_rows(h);
        self.contact_force
            .iter_mut()
            .for_each(|f| *f = Vector3::zeros());
        if m > 0 {
            self.solve_rows(m);
        }
        let ws = &mut self.ws;
        self.robot.solve(&mut ws.force);
        ws.v_next.copy_from(&self.v);
        ws.v_next += &ws.force;
        self.robot
            .integrate(&self.q, &self.ws.v_next, h, &mut self.ws.q_next);
        self.accept_step(h);
    }

    /// `f = τ − b(q, v) + servo − damping + pushes` in `ws.force`, and `M̃` in the robot's mass
    /// matrix. It leaves the body placements and Jacobian columns at q.
    fn generalised_force(&mut self, h: f64) {
        let ws = &mut self.ws;
        ws.force.copy_from(self.robot.nle(&self.q, &self.v));
        ws.force.neg_mut();
        let command = &self.pipeline.applied;
        let period = self.options.period;
        let into_period = (self.t + h - self.tick as f64 * period).clamp(0.0, period);
        let m = self.robot.mass_matrix_after_nle();
        for (k, &iv) in self.info.actuated_v_index.iter().enumerate() {
            let p = &self.props[k];
            let mut tau = command.tau[k] - p.damping * self.v[iv];
            let mut diagonal = p.armature + h * p.damping;
            if CommandMode::servoed(command, k) {
                // The simulator's own servo gains (a plant property), on the joints the command
                // servoes. The position reference moves at the velocity reference through the
                // period (docs/bridge.md, Command); at the step's end it is q_ref + v_ref t⁺:
                // τ = kp (q_ref + v_ref t⁺ − q − h v⁺) + kd (v_ref − v⁺), the implicit servo.
                let g = &self.gains[k];
                let iq = self.act_q[k];
                let q_ref = command.q_ref[k] + command.v_ref[k] * into_period;
                tau += g.kp * (q_ref - self.q[iq]) + g.kd * (command.v_ref[k] - self.v[iv])
                    - h * g.kp * self.v[iv];
                diagonal += h * (g.kd + h * g.kp);
            }
            ws.force[iv] += tau;
            m[(iv, iv)] += diagonal;
        }
        for push in &self.pushes {
            if self.t >= push.start && self.t < push.end {
                // A wrench at point P of body B: τ = J_linᵀ f + J_angᵀ (τ_P + (p_P − p_B) × f).
                self.robot.body_jacobian(push.at.body, &mut ws.J);
                let X_WB = self.robot.body_pose(push.at.body);
                let r = X_WB.rotation * push.at.X_BF.translation.vector;
                let torque = push.torque + r.cross(&push.force);
                for c in 0..ws.J.ncols() {
                    let col = ws.J.column(c);
                    ws.force[c] += col.fixed_rows::<3>(0).dot(&push.force)
                        + col.fixed_rows::<3>(3).dot(&torque);
                }
            }
        }
    }

    /// Fills `Jt`, `b` and the blocks for the candidates near the ground and the joints with dry
    /// friction; returns the number of rows.
    fn build_rows(&mut self, h: f64) -> usize {
        let ws = &mut self.ws;
        ws.blocks.clear();
        ws.active.clear();
        ws.limited.clear();
        let mut rows = 0;
        if let Some(ground) = self.options.ground {
            let n = ground.normal;
            let t1 = n
                .cross(&if n.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                })
                .normalize();
            let t2 = n.cross(&t1);
            let c = &self.options.contact;
            for (body, range, bound) in &self.body_groups {
                // Broad phase: a body whose bounding sphere is beyond the margin has no contact;
                // its candidates get that sphere's distance, a lower bound of theirs.
                let far = n.dot(&self.robot.body_origin(*body)) - ground.offset - bound;
                if far > c.margin {
                    ws.distance[range.clone()].fill(far);
                    ws.warm[range.clone()].fill([0.0; 3]);
                    ws.anchor[*body] = None;
                    continue;
                }
                let X_WB = self.robot.body_pose(*body);
                let X_anchor = *ws.anchor[*body].get_or_insert(X_WB);
                let (first_active, mut creep_max) = (ws.active.len(), 0.0_f64);
                for i in range.clone() {
                    let cand = &self.candidates[i];
                    let p_WC = self.robot.body_point(cand.body, &cand.p_BC) - n * cand.radius;
                    let phi = n.dot(&p_WC) - ground.offset;
                    ws.distance[i] = phi;
                    if phi > c.margin {
                        ws.warm[i] = [0.0; 3];
                        continue;
                    }
                    // Row d of a point p_WC: dᵀ v_O + (p_WC × d)ᵀ ω for each column [v_O; ω] of
                    // the world Jacobian at the world origin: a body point moves at v_O + ω × p_WC.
                    let dof = self.robot.last_dof(cand.body);
                    let nv = ws.J.ncols();
                    for (k, d) in [n, t1, t2].iter().enumerate() {
                        let pd = p_WC.cross(d);
                        let column =
                            &mut ws.Jt.as_mut_slice()[(rows + k) * nv..(rows + k + 1) * nv];
                        column.fill(0.0);
                        for &j in self.robot.path(dof) {
                            let s = self.robot.world_column(j);
                            column[j] = d.dot(&s.linear) + pd.dot(&s.angular);
                        }
                    }
                    // Non-penetration after the step: φ + h u_n ≥ 0 for a gap, and a penetration
                    // beyond the slop removed at the rate erp per step.
                    let target = if phi >= 0.0 {
                        -phi / h
                    } else {
                        c.erp * (-phi - c.slop).max(0.0) / h
                    };
                    ws.blocks.push(Block::Contact {
                        row: rows,
                        mu: ground.mu,
                        target,
                    });
                    // Friction anchor: a body whose contacts stick does not creep. A
                    // velocity-level solve leaves a tangential velocity within its tolerance,
                    // which integrates into a slow slide of a standing sole (µm/s, always the
                    // same way under a repeated motion); each point's creep from where the
                    // body's anchored pose puts it, beyond the slop, is pulled back at the rate
                    // erp per step, as a penetration is pushed out. One pose per body keeps
                    // the pulls of its points those of one rigid motion.
                    let creep = X_WB * nalgebra::Point3::from(cand.p_BC)
                        - X_anchor * nalgebra::Point3::from(cand.p_BC);
                    let (e1, e2) = (t1.dot(&creep), t2.dot(&creep));
                    ws.anchor_pull[i] = [e1, e2];
                    creep_max = creep_max.max(e1.hypot(e2));
                    ws.lambda[rows..rows + 3].copy_from_slice(&ws.warm[i]);
                    ws.active.push(i);
                    ws.row_dof[rows..rows + 3].fill(dof);
                    rows += 3;
                }
                // The body's largest creep beyond the slop sets one rate for all its points, so
                // that their pulls are those of one rigid motion (a point pulled alone while
                // the others hold would ask the foot for a motion no rigid body has).
                let rate = if creep_max > c.slop {
                    c.erp * (creep_max - c.slop) / (h * creep_max)
                } else {
                    0.0
                };
                for &i in &ws.active[first_active..] {
                    let [e1, e2] = ws.anchor_pull[i];
                    ws.anchor_pull[i] = [-rate * e1, -rate * e2];
                }
            }
        }
        if self.options.joint_limits {
            for (k, &iv) in self.info.actuated_v_index.iter().enumerate() {
                let iq = self.act_q[k];
                let (lower, upper) = self.limits[k];
                // A joint near a limit gets a row J = ±e_k, like a contact normal.
                let (gap, sign) = if self.q[iq] - lower < upper - self.q[iq] {
                    (self.q[iq] - lower, 1.0)
                } else {
                    (upper - self.q[iq], -1.0)
                };
                if gap > LIMIT_MARGIN {
                    ws.warm_limit[k] = 0.0;
                    continue;
                }
                let mut column = ws.Jt.column_mut(rows);
                column.fill(0.0);
                column[iv] = sign;
                let target = if gap >= 0.0 {
                    -gap / h
                } else {
                    self.options.contact.erp * -gap / h
                };
                ws.blocks.push(Block::Unilateral { row: rows, target });
                ws.limited.push(k);
                ws.lambda[rows] = ws.warm_limit[k];
                ws.row_dof[rows] = iv;
                rows += 1;
            }
        }
        for (k, &iv) in self.info.actuated_v_index.iter().enumerate() {
            let coulomb = self.props[k].coulomb;
            if coulomb > 0.0 {
                let mut column = ws.Jt.column_mut(rows);
                column.fill(0.0);
                column[iv] = 1.0;
                ws.blocks.push(Block::Bounded {
                    row: rows,
                    limit: h * coulomb,
                });
                ws.lambda[rows] = ws.warm_joint[k];
                ws.row_dof[rows] = iv;
                rows += 1;
            }
        }
        rows
    }

    /// Forms `Z = L⁻ᵀ Jᵀ`, `W = J M̃⁻¹ Jᵀ = Zᵀ D⁻¹ Z` and `b = J v_free = J v + (D⁻¹ Z)ᵀ L⁻ᵀ h f`,
    /// solves for λ and adds `Jᵀ λ` to the generalised impulse `h f` in `ws.force`.
    fn solve_rows(&mut self, m: usize) {
        let ws = &mut self.ws;
        let nv = ws.v_next.len();
        for k in 0..nv {
            ws.column[k] = 1.0 / self.robot.pivot(k);
        }
        ws.half.copy_from(&ws.force);
        self.robot.solve_half_full(ws.half.as_mut_slice());
        for i in 0..m {
            let path = self.robot.path(ws.row_dof[i]);
            let n = path.len();
            let jt = &ws.Jt.as_slice()[i * nv..(i + 1) * nv];
            let z = &mut ws.Z.as_mut_slice()[i * nv..(i + 1) * nv];
            z.copy_from_slice(jt);
            self.robot.solve_half(z, path);
            let zc = &mut ws.Zc.as_mut_slice()[i * nv..i * nv + n];
            let zs = &mut ws.Zs.as_mut_slice()[i * nv..i * nv + n];
            let mut b = 0.0;
            for (a, &k) in path.iter().enumerate() {
                let s = z[k] * ws.column[k];
                zc[n - 1 - a] = z[k];
                zs[n - 1 - a] = s;
                b += jt[k] * self.v[k] + s * ws.half[k];
            }
            ws.b[i] = b;
        }
        // W_ij = Σ_k Z_ki D_k⁻¹ Z_kj over the dofs k supporting both rows: Z = L⁻ᵀ Jᵀ is zero
        // off a row's path to the root, since L⁻ᵀ only moves entries towards the root, so the sum
        // runs over the path of the rows' nearest common ancestor, the first entries of both
        // packed columns.
        let rows = ws.W.nrows();
        for i in 0..m {
            let di = ws.row_dof[i];
            let z = &ws.Zc.as_slice()[i * nv..(i + 1) * nv];
            for j in i..m {
                let shared = self.robot.shared(di, ws.row_dof[j]);
                let zs = &ws.Zs.as_slice()[j * nv..j * nv + shared];
                let w = dot(&z[..shared], zs);
                let W = ws.W.as_mut_slice();
                W[j * rows + i] = w;
                W[i * rows + j] = w;
            }
        }
        // A sticking contact's tangential rows aim at its anchor's pull instead of zero:
        // `u − pull = W λ + (b − pull)`.
        for (k, &i) in ws.active.iter().enumerate() {
            let [p1, p2] = ws.anchor_pull[i];
            ws.b[3 * k + 1] -= p1;
            ws.b[3 * k + 2] -= p2;
        }
        let report = solver::solve(
            &ws.W,
            &ws.b[..m],
            &ws.blocks,
            &mut ws.lambda[..m],
            &mut ws.sweep[..2 * m],
            self.options.contact.solver,
        );
        self.last_iterations = report.iterations;
        if !report.converged {
            self.faults.record(FaultKind::ContactSolver);
        }
        // h f + Jᵀ λ, solved once by the caller.
        for i in 0..m {
            let l = ws.lambda[i];
            if l != 0.0 {
                let jt = &ws.Jt.as_slice()[i * nv..(i + 1) * nv];
                for &k in self.robot.path(ws.row_dof[i]) {
                    ws.force[k] += l * jt[k];
                }
            }
        }
        // Contact forces for logs and sensors, and warm starts for the next step.
        let h = self.options.dt;
        let n = self.options.ground.map_or(Vector3::z(), |g| g.normal);
        let t1 = n
            .cross(&if n.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            })
            .normalize();
        let t2 = n.cross(&t1);
        let mu = self.options.ground.map_or(0.0, |g| g.mu);
        for (body, _, _) in &self.body_groups {
            ws.body_presses[*body] = false;
        }
        for (k, &i) in ws.active.iter().enumerate() {
            let l = &ws.lambda[3 * k..3 * k + 3];
            ws.warm[i] = [l[0], l[1], l[2]];
            self.contact_force[i] = (n * l[0] + t1 * l[1] + t2 * l[2]) / h;
            let body = self.candidates[i].body;
            if l[0] > 0.0 {
                ws.body_presses[body] = true;
                // A point whose friction is at the cone slides, and its body with it: it is
                // anchored again where the next step finds it.
                if l[1].hypot(l[2]) >= mu * l[0] * (1.0 - ANCHOR_CONE_SLACK) {
                    ws.anchor[body] = None;
                }
            }
        }
        // So is a body that no longer presses.
        for (body, _, _) in &self.body_groups {
            if !ws.body_presses[*body] {
                ws.anchor[*body] = None;
            }
        }
        let mut row = 3 * ws.active.len();
        for &k in &ws.limited {
            ws.warm_limit[k] = ws.lambda[row];
            row += 1;
        }
        for (k, p) in self.props.iter().enumerate() {
            if p.coulomb > 0.0 {
                ws.warm_joint[k] = ws.lambda[row];
                row += 1;
            }
        }
    }

    /// Checks the new state, counts faults, moves time and runs fall detection.
    fn accept_step(&mut self, h: f64) {
        let ws = &mut self.ws;
        let finite =
            ws.v_next.iter().all(|x| x.is_finite()) && ws.q_next.iter().all(|x| x.is_finite());
        if finite {
            self.q.copy_from(&ws.q_next);
            self.v.copy_from(&ws.v_next);
            if self.v.amax() > self.options.max_velocity {
                self.faults.record(FaultKind::ExplodingVelocity);
            }
        } else {
            // Keep the last finite configuration and stop the motion.
            self.faults.record(FaultKind::NonFinite);
            self.v.fill(0.0);
            ws.warm.iter_mut().for_each(|w| *w = [0.0; 3]);
            ws.anchor.iter_mut().for_each(|a| *a = None);
        }
        self.detect_fall();
        self.advance_clock(h);
    }

    /// Runs fall detection on the distances of the start of the step.
    fn detect_fall(&mut self) {
        let Some(ground) = self.options.ground else {
            return;
        };
        if let Some(height) = self.base_height() {
            self.fall.check_base(self.t, height);
        }
        let touch = self.options.fall.touch_distance;
        for (body, range, _) in &self.body_groups {
            if !self.body_is_foot[*body]
                && self.ws.distance[range.clone()].iter().any(|&d| d <= touch)
            {
                self.fall.body_touches(self.t, *body);
            }
        }
        for (k, foot) in self.feet.iter().enumerate() {
            let in_contact = self
                .body_groups
                .iter()
                .filter(|(body, _, _)| *body == foot.body)
                .flat_map(|(_, range, _)| range.clone())
                .any(|i| self.candidates[i].foot == Some(k) && self.ws.distance[i] <= touch);
            let p = self
                .robot
                .body_point(foot.body, &foot.X_BF.translation.vector);
            self.fall
                .check_foot(self.t, k, in_contact, p, ground.normal);
        }
    }
}
