"""Damped-least-squares inverse kinematics on MuJoCo's site Jacobian (position + fixed orientation).

Robot-agnostic: a chain is a list of hinge/slide joint names ending at a site. Each call runs a few
Gauss-Newton steps `dq = J^T (J J^T + lambda^2 I)^-1 e` warm-started from the previous solution, so
following a smoothly moving 50 Hz target needs 1-3 iterations. We measured this to be cheaper than a
general IK library for two 6-DoF chains (no dependency, no Python-side model copy).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

IK_DAMPING = 0.03
"""lambda of the damped least squares (metres / radians); keeps steps bounded near singularities."""

IK_MAX_STEP_RAD = 0.35
"""Largest joint change per iteration; an unreachable target is approached, never jumped to."""

IK_ORIENTATION_WEIGHT = 0.4
"""Metres of position error one radian of orientation error is worth."""


def _orientation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Rotation vector taking `current` to `target` (both 3x3), in the world frame."""
    r = target @ current.T
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, r.reshape(-1))
    vel = np.empty(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel


@dataclass
class IKChain:
    """One arm: its joints (qpos/dof addresses, limits) and its end site."""

    site_id: int
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def from_names(cls, model: mujoco.MjModel, joint_names: list[str], site_name: str) -> IKChain:
        ids = [model.joint(n).id for n in joint_names]
        return cls(
            site_id=model.site(site_name).id,
            qpos_adr=np.array([model.jnt_qposadr[i] for i in ids]),
            dof_adr=np.array([model.jnt_dofadr[i] for i in ids]),
            lower=np.array([model.jnt_range[i][0] for i in ids]),
            upper=np.array([model.jnt_range[i][1] for i in ids]),
        )


class DampedLeastSquaresIK:
    """Solves several chains at once on a private MjData (the simulation's data is never touched)."""

    def __init__(self, model: mujoco.MjModel, chains: list[IKChain]):
        self.model = model
        self.data = mujoco.MjData(model)
        self.chains = chains
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    def solve(
        self,
        q_init: list[np.ndarray],
        positions: list[np.ndarray],
        rotations: list[np.ndarray],
        iterations: int = 3,
        tolerance: float = 1e-4,
    ) -> list[np.ndarray]:
        """Joint values for each chain reaching positions[i] with orientation rotations[i] (3x3)."""
        m, d = self.model, self.data
        qs = [np.array(q, dtype=np.float64) for q in q_init]
        for _ in range(iterations):
            for chain, q in zip(self.chains, qs, strict=True):
                d.qpos[chain.qpos_adr] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            worst = 0.0
            for k, chain in enumerate(self.chains):
                pos = d.site_xpos[chain.site_id]
                rot = d.site_xmat[chain.site_id].reshape(3, 3)
                err = np.concatenate(
                    [positions[k] - pos, IK_ORIENTATION_WEIGHT * _orientation_error(rotations[k], rot)]
                )
                worst = max(worst, float(np.abs(err).max()))
                mujoco.mj_jacSite(m, d, self._jacp, self._jacr, chain.site_id)
                jac = np.vstack([self._jacp[:, chain.dof_adr], IK_ORIENTATION_WEIGHT * self._jacr[:, chain.dof_adr]])
                jjt = jac @ jac.T
                jjt[np.diag_indices(6)] += IK_DAMPING**2
                dq = jac.T @ np.linalg.solve(jjt, err)
                dq = np.clip(dq, -IK_MAX_STEP_RAD, IK_MAX_STEP_RAD)
                qs[k] = np.clip(qs[k] + dq, chain.lower, chain.upper)
            if worst < tolerance:
                break
        return qs

    def forward(self, qs: list[np.ndarray]) -> list[np.ndarray]:
        """Site positions for the given joint values (forward kinematics)."""
        for chain, q in zip(self.chains, qs, strict=True):
            self.data.qpos[chain.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return [self.data.site_xpos[c.site_id].copy() for c in self.chains]
