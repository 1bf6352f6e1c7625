"""The cell linearised at a pressing pose: the command-to-force plant Zd → Fz that the force
controller sees (``design-force``'s default design plant, in place of G_R G_Pc of eq. 5.26, 5.6)
and the surface-to-force response GP0(jω) of the whole flexible robot with its joint controller
(beyond the lumped model of eq. 5.7).

In contact the joint PI loops hold the contact force by their integral action: the motors give
way before the integrators catch up, a compliance between 3 and 60 rad/s that the free-space
displacement model G_R lacks (the cell's gain there is 0.4–0.8 of G_R G_Pc's).

The lumped model of §5.3 has one mass and one spring in z; the flexible KR500 has six joint–motor
modes, some near the spindle frequency (the lumped resonance √(KRz/MRz) is ≈ 92 rad/s, the
disturbance of §5.7 is at 115 rad/s), where one mode cannot predict the force. Here the plant's
right-hand side (the compiled kernel, Coulomb friction left out: it is not linear) is
differentiated numerically at the static pressing state, the cascade is added in continuous form
(εv = −Kp δθl, e = εv − δθ̇l, ξ̇ = e, δΓm = N⁻ᵀ Me(q_d)(Kv e + Ki ξ), the 2 ms and 0.5 ms loops
being fast against 115 rad/s), and the inputs are the surface height Z0 and its rate Ż0.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from fswgen.sim.cell import ContactData


def _contact_data(plant, process, z0: float) -> ContactData:
    from fswgen.sim.cell import no_contact

    base = no_contact(plant.model.robot)
    return ContactData(process.kind(), process.params(), np.array([z0, 0.0, 1.0]), np.zeros(3), base.chain, base.base)


@dataclass(frozen=True)
class LinearCell:
    """ẋ = A x + b_cmd Zd + b_z0 Z0 + b_rate Ż0, Fz = c x + d_z0 Z0 + d_rate Ż0; x the 4n plant
    states and the n velocity-loop integrators; Zd the tool-position correction into the
    workpiece (along −z7, as the force loop sends it); Fz the sensor's axial force (+z7)."""

    A: np.ndarray
    b_cmd: np.ndarray
    b_z0: np.ndarray
    b_rate: np.ndarray
    c: np.ndarray
    d_z0: float
    d_rate: float

    def command_system(self) -> control.StateSpace:
        """Zd → Fz: the plant the force controller sees (what G_R G_Pc approximates)."""
        return control.ss(self.A, self.b_cmd[:, None], self.c[None, :], np.zeros((1, 1)))

    def surface_response(self, omegas) -> np.ndarray:
        """Fz(jω)/Z0(jω) (N/m) with the force loop open: GP0 of the whole cell."""
        identity = np.eye(self.A.shape[0])
        out = []
        for w in np.atleast_1d(omegas):
            s = 1j * w
            state = np.linalg.solve(s * identity - self.A, self.b_z0 + s * self.b_rate)
            out.append(self.c @ state + self.d_z0 + s * self.d_rate)
        return np.array(out)


def tangent_process(process, force: float, environment: float = 1.0):
    """The process with its axial-force model replaced by the tangent at ``force`` (ḋp = 0), Ke and
    fe scaled by ``environment``: Fz = environment (Ke dp + fe ḋp), which presses with the same
    force at its own depth. At scale 1 the cell linearised on it is the cell linearised on the
    process itself (the same slopes, the same force, hence the same geometric stiffness)."""
    import dataclasses

    from fswgen.fsw.process import LinearAxialModel, rates_at

    Ke, fe = rates_at(process.model, force)
    return dataclasses.replace(process, model=LinearAxialModel(environment * Ke, environment * fe))


def linear_cell(
    plant, controller, q_d: np.ndarray, force: float, process, environment: float = 1.0, robot: float = 1.0
) -> LinearCell:
    """The cell pressing with ``force`` at the command q_d, linearised; ``environment`` scales the
    workpiece's Ke and fe (:func:`tangent_process`), ``robot`` the joints' stiffness and damping."""
    from fswgen.kinematics.jacobians import jacobian, joint_offset
    from fswgen.kinematics.transforms import frame_transform
    from fswgen.sim.simulator import static_link_position

    if environment != 1.0:
        process = tangent_process(process, force, environment)
    if robot != 1.0:
        plant = plant.with_stiffness(robot)
    n = plant.n
    data = plant.data._replace(fc=np.zeros(n), fcm=np.zeros(n))
    R = frame_transform(plant.model.robot, q_d)[:3, :3]
    q0 = static_link_position(plant, q_d, np.concatenate([-force * R[2], np.zeros(3)]))
    z0 = float(frame_transform(plant.model.robot, q0)[2, 3]) + process.model.depth_for(force)
    contact = _contact_data(plant, process, z0)
    cell = plant.cell
    x0 = np.concatenate([q0, np.zeros(n), q_d, np.zeros(n)])
    kp, kv, ki = controller.gains
    me = plant.inertia(q_d) + data.rotor_inertia
    motor_gain = data.gear_inv_t @ me  # δΓm = N⁻ᵀ Me δa

    # the motor torque that holds the operating point (feed-forward + integrator)
    def rhs(x, surface, torque):
        return cell.derivative(data, contact._replace(surface=surface), x, 0.0, torque, np.zeros(6), False)

    base_surface = contact.surface.copy()
    torque0 = _holding_torque(cell, data, contact, x0)
    size = 4 * n
    A = np.zeros((size + n, size + n))
    eps = 1e-7
    for j in range(size):
        h = eps * max(1.0, abs(x0[j]))
        up, down = x0.copy(), x0.copy()
        up[j] += h
        down[j] -= h
        A[:size, j] = (rhs(up, base_surface, torque0) - rhs(down, base_surface, torque0)) / (2 * h)
    Bm = np.zeros((size, n))  # ∂ẋ/∂Γm
    for j in range(n):
        up, down = torque0.copy(), torque0.copy()
        up[j] += 1.0
        down[j] -= 1.0
        Bm[:, j] = (rhs(x0, base_surface, up) - rhs(x0, base_surface, down)) / 2.0
    # the cascade: e = −Kp δθl − δθ̇l, δa = Kv e + Ki ξ, ξ̇ = e
    E = np.zeros((n, size + n))
    E[:, 2 * n : 3 * n] = -kp * np.eye(n)
    E[:, 3 * n : 4 * n] = -np.eye(n)
    accel = kv * E
    accel[:, size:] += ki * np.eye(n)
    A[:size] += Bm @ motor_gain @ accel
    A[size:] = E
    # inputs: Z0 and Ż0 (surface = [z0, amplitude, ω]: at t = 0, Ż0 = amplitude ω with ω = 1)
    B = np.zeros((size + n, 2))
    C = np.zeros(size + n)
    D = np.zeros(2)

    def force_of(x, surface):  # the sensor's axial force on the tool, +z7 (the simulator's Fzm)
        return -cell.contact(contact._replace(surface=surface), x[:n].copy(), x[n : 2 * n].copy(), 0.0)[0][2]

    for k, delta in enumerate((np.array([1e-7, 0.0, 0.0]), np.array([0.0, 1e-7, 0.0]))):
        up, down = base_surface + delta, base_surface - delta
        B[:size, k] = (rhs(x0, up, torque0) - rhs(x0, down, torque0)) / 2e-7
        D[k] = (force_of(x0, up) - force_of(x0, down)) / 2e-7
    for j in range(2 * n):
        h = eps * max(1.0, abs(x0[j]))
        up, down = x0.copy(), x0.copy()
        up[j] += h
        down[j] -= h
        C[j] = (force_of(up, base_surface) - force_of(down, base_surface)) / (2 * h)
    # the command: a correction Zd into the workpiece, along the pressing direction −z7 of the
    # tool at q_d (the force loop's, fswgen.force.loop), is the joint offset J⁻¹ [−Zd z7; 0] (J⁺: n > 6)
    pressing = -frame_transform(plant.model.robot, q_d)[:3, 2]
    joint = joint_offset(jacobian(plant.model.robot, q_d), np.concatenate([pressing, np.zeros(3)]))
    b_cmd = np.zeros(size + n)
    b_cmd[:size] = Bm @ motor_gain @ (kv * kp * joint)
    b_cmd[size:] = kp * joint
    return LinearCell(A, b_cmd, B[:, 0], B[:, 1], C, float(D[0]), float(D[1]))


def _holding_torque(cell, data, contact, x0) -> np.ndarray:
    """Γm with θ̈l = 0 at x0 (the motors at rest holding the joint torque); ẋ is affine in Γm, so
    the linearisation does not depend on it, but the operating point is then an equilibrium."""
    n = data.stiffness.shape[0]
    derivative = cell.derivative(data, contact, x0, 0.0, np.zeros(n), np.zeros(6), False)
    return -data.rotor * (data.gear @ derivative[3 * n :])
