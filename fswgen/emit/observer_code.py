"""C99 and numba code of the deflection/force observer (fswgen/observer.py), emitted with the model.

C: a state struct and ``<p>_observer_init`` / ``<p>_observer_step`` (one Euler step of period
Ts with the measurements θl, θ̇l, I at its start; no allocation; a Cholesky solve for M⁻¹), on the
emitted simplified ``<p>_Ms`` / ``<p>_Hs`` (or ``<p>_M`` / ``<p>_H`` without simplification).
numba: ``observer_init(theta_l, bandwidth, period)`` → state array [z1, z2, z3, l1, l2, l3, Ts],
``observer_step(state, theta_l, dtheta_l, current)`` in place.
"""

from __future__ import annotations

from fswgen.dynamics.model import SymbolicModel
from fswgen.emit.printers import literal


def _array(values) -> str:
    return "{" + ", ".join(literal(float(v)) for v in values) + "}"


def observer_c(model: SymbolicModel, prefix: str, simplified: bool) -> tuple[str, str]:
    """(header declarations, source) of the C observer."""
    robot = model.robot
    d = robot.drives
    n = robot.n
    m_fn, h_fn = (f"{prefix}_Ms", f"{prefix}_Hs") if simplified else (f"{prefix}_M", f"{prefix}_H")
    N = d.ratio_matrix()
    decl = f"""/* Deflection/force observer state (fswgen/observer.py): z1 = q, z2 = qd, z3 = w. */
typedef struct {{
    double z1[{n}], z2[{n}], z3[{n}];
    double l1, l2, l3, period;
}} {prefix}_observer;

/* Start at rest at the motor-side positions; gains l1 = 3 w0, l2 = 3 w0^2, l3 = w0^3. */
void {prefix}_observer_init({prefix}_observer *obs, const double theta_l[], double bandwidth, double period);

/* One Euler step of obs->period with the measurements at its start (theta_l, dtheta_l, current). */
void {prefix}_observer_step({prefix}_observer *obs, const double theta_l[], const double dtheta_l[],
                            const double current[]);"""
    src = f"""void {prefix}_observer_init({prefix}_observer *obs, const double theta_l[], double bandwidth,
                            double period)
{{
    int j;
    for (j = 0; j < {n}; ++j) {{
        obs->z1[j] = theta_l[j];
        obs->z2[j] = 0.0;
        obs->z3[j] = 0.0;
    }}
    obs->l1 = 3.0 * bandwidth;
    obs->l2 = 3.0 * bandwidth * bandwidth;
    obs->l3 = bandwidth * bandwidth * bandwidth;
    obs->period = period;
}}

void {prefix}_observer_step({prefix}_observer *obs, const double theta_l[], const double dtheta_l[],
                            const double current[])
{{
    const double gear[{n * n}] = {_array(N.ravel())};
    const double stiffness[{n}] = {_array(d.stiffness)};
    const double kt[{n}] = {_array(d.torque_constant)};
    const double fcm[{n}] = {_array([f.Fc for f in d.friction])};
    const double fvm[{n}] = {_array([f.Fv for f in d.friction])};
    const double fc[{n}] = {_array([f.Fc for f in robot.friction])};
    const double fv[{n}] = {_array([f.Fv for f in robot.friction])};
    double M[{n * n}], H[{n}], gamma[{n}], motor[{n}], acc[{n}], e[{n}], extra[{n}];
    int i, j, k;
    for (i = 0; i < {n}; ++i) {{
        double rate = 0.0;
        for (j = 0; j < {n}; ++j) rate += gear[i * {n} + j] * dtheta_l[j];
        motor[i] = kt[i] * current[i] - (fcm[i] * (double)((rate > 0.0) - (rate < 0.0)) + fvm[i] * rate);
    }}
    for (j = 0; j < {n}; ++j) {{
        gamma[j] = 0.0;
        for (i = 0; i < {n}; ++i) gamma[j] += gear[i * {n} + j] * motor[i];
        e[j] = theta_l[j] - gamma[j] / stiffness[j] - obs->z1[j];
    }}
    {prefix}_Textra(obs->z1, extra);
    {m_fn}(obs->z1, M);
    {h_fn}(obs->z1, obs->z2, H);
    for (j = 0; j < {n}; ++j) {{
        const double v = obs->z2[j];
        acc[j] = gamma[j] - H[j] - (fc[j] * (double)((v > 0.0) - (v < 0.0)) + fv[j] * v) - extra[j];
    }}
    /* Cholesky M = L L^T in place (lower triangle), then L y = rhs, L^T acc = y */
    for (j = 0; j < {n}; ++j) {{
        double s = M[j * {n} + j];
        for (k = 0; k < j; ++k) s -= M[j * {n} + k] * M[j * {n} + k];
        M[j * {n} + j] = sqrt(s);
        for (i = j + 1; i < {n}; ++i) {{
            double t = M[i * {n} + j];
            for (k = 0; k < j; ++k) t -= M[i * {n} + k] * M[j * {n} + k];
            M[i * {n} + j] = t / M[j * {n} + j];
        }}
    }}
    for (i = 0; i < {n}; ++i) {{
        for (k = 0; k < i; ++k) acc[i] -= M[i * {n} + k] * acc[k];
        acc[i] /= M[i * {n} + i];
    }}
    for (i = {n} - 1; i >= 0; --i) {{
        for (k = i + 1; k < {n}; ++k) acc[i] -= M[k * {n} + i] * acc[k];
        acc[i] /= M[i * {n} + i];
    }}
    for (j = 0; j < {n}; ++j) {{
        const double z1 = obs->z1[j], z2 = obs->z2[j], z3 = obs->z3[j], h = obs->period;
        obs->z1[j] = z1 + h * (z2 + obs->l1 * e[j]);
        obs->z2[j] = z2 + h * (acc[j] + z3 + obs->l2 * e[j]);
        obs->z3[j] = z3 + h * (obs->l3 * e[j]);
    }}
}}"""
    return decl, src


def observer_numba(model: SymbolicModel, simplified: bool) -> str:
    robot = model.robot
    d = robot.drives
    n = robot.n
    m_fn, h_fn = ("Ms", "Hs") if simplified else ("M", "H")
    N = d.ratio_matrix()
    return f'''OBS_GEAR = np.array({[float(x) for x in N.ravel()]}).reshape(({n}, {n}))
OBS_STIFFNESS = np.array({[float(x) for x in d.stiffness]})
OBS_KT = np.array({[float(x) for x in d.torque_constant]})
OBS_FCM = np.array({[f.Fc for f in d.friction]})
OBS_FVM = np.array({[f.Fv for f in d.friction]})
OBS_FC = np.array({[f.Fc for f in robot.friction]})
OBS_FV = np.array({[f.Fv for f in robot.friction]})


@njit(cache=True)
def observer_init(theta_l, bandwidth, period):
    """State [z1, z2, z3, l1, l2, l3, period] at rest at the motor-side positions."""
    state = np.zeros({3 * n + 4})
    state[:{n}] = theta_l
    state[{3 * n}] = 3.0 * bandwidth
    state[{3 * n + 1}] = 3.0 * bandwidth * bandwidth
    state[{3 * n + 2}] = bandwidth * bandwidth * bandwidth
    state[{3 * n + 3}] = period
    return state


@njit(cache=True)
def observer_step(state, theta_l, dtheta_l, current):
    """One Euler step of the observer with the measurements at its start, in place."""
    rate = OBS_GEAR @ dtheta_l
    motor = OBS_KT * current - (OBS_FCM * np.sign(rate) + OBS_FVM * rate)
    gamma = OBS_GEAR.T @ motor
    z1 = state[:{n}].copy()
    z2 = state[{n}:{2 * n}].copy()
    z3 = state[{2 * n}:{3 * n}].copy()
    e = theta_l - gamma / OBS_STIFFNESS - z1
    extra = Textra(z1)
    rhs = gamma - {h_fn}(z1, z2) - (OBS_FC * np.sign(z2) + OBS_FV * z2) - extra
    acc = np.linalg.solve({m_fn}(z1), rhs)
    h = state[{3 * n + 3}]
    state[:{n}] = z1 + h * (z2 + state[{3 * n}] * e)
    state[{n}:{2 * n}] = z2 + h * (acc + z3 + state[{3 * n + 1}] * e)
    state[{2 * n}:{3 * n}] = z3 + h * (state[{3 * n + 2}] * e)
'''
