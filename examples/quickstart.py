"""Quickstart: inverse and forward kinematics, the Jacobian and the indices of the paper's device.

Run: .venv/bin/python examples/quickstart.py
"""

import numpy as np

import parahaptic as ph

dev = ph.Device(ph.Design.paper())  # Table 2, metres
poses = np.array(
    [
        ph.HOME,  # (0, 0, 150 mm, 0, 0, 0)
        [0.020, -0.010, 0.160, *np.radians([10.0, -5.0, 20.0])],
    ]
)
ik = dev.ik(poses)
print("q_A (deg):\n", np.degrees(ik.q_a).round(6))

fk = dev.fk(ik.q_a, ik.theta5)  # back from the motor angles and the three θ5 sensors
print("FK(IK(u)) - u:", np.abs(fk.pose - poses).max(), "sensor residual (m):", fk.residual)

ev = dev.evaluate(poses)
print("det G_u^A:", ev.det.round(4))
print("isotropy σ_i:", ev.indices.isotropy.round(6), "σ_F (m):", ev.indices.force_ratio.round(6))

# The motor torques that make the plate push 20 N upwards at home (holding a 20 N load):
# T_u = G_u^Aᵀ T_A (eq 34), so T_A = G_A^uᵀ T_u.
g_a_u = np.linalg.inv(ev.g_u_a[0])
t_a = g_a_u.T @ [0, 0, 20.0, 0, 0, 0]
print("T_A for 20 N up (N·m):", t_a.round(4))
print("check, plate wrench (N, N·m):", dev.statics(ph.HOME, t_a).round(9))
