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
        self._err = np.zeros(6)
        self._jacs = [np.zeros((6, len(c.dof_adr))) for c in chains]
        self._damping = IK_DAMPING**2 * np.eye(6)

    def solve(
        self,
        q_init: list[np.ndarray],
        positions: list[np.ndarray],
        rotations: list[np.ndarray],
        iterations: int = 3,
        tolerance: float = 1e-5,
    ) -> list[np.ndarray]:
        """Joint values for each chain reaching positions[i] with orientation rotations[i] (3x3).

        Stops early once every chain's weighted pose error is below `tolerance` (a held target then
        costs one forward-kinematics pass).
        """
        m, d = self.model, self.data
        qs = [np.array(q, dtype=np.float64) for q in q_init]
        jacp, jacr, err = self._jacp, self._jacr, self._err
        damping = self._damping
        for _ in range(iterations):
            for chain, q in zip(self.chains, qs, strict=True):
                d.qpos[chain.qpos_adr] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            worst = 0.0
            steps = []
            for k, chain in enumerate(self.chains):
                err[:3] = positions[k] - d.site_xpos[chain.site_id]
                current = d.site_xmat[chain.site_id].reshape(3, 3)
                err[3:] = IK_ORIENTATION_WEIGHT * _orientation_error(rotations[k], current)
                worst = max(worst, float(np.abs(err).max()))
                mujoco.mj_jacSite(m, d, jacp, jacr, chain.site_id)
                jac = self._jacs[k]
                jac[:3] = jacp[:, chain.dof_adr]
                jac[3:] = jacr[:, chain.dof_adr]
                jac[3:] *= IK_ORIENTATION_WEIGHT
                dq = jac.T @ np.linalg.solve(jac @ jac.T + damping, err)
                steps.append(dq)
            if worst < tolerance:
                break
            for k, chain in enumerate(self.chains):
                step = np.clip(steps[k], -IK_MAX_STEP_RAD, IK_MAX_STEP_RAD)
                qs[k] = np.minimum(np.maximum(qs[k] + step, chain.lower), chain.upper)
        return qs

    def forward(self, qs: list[np.ndarray]) -> list[np.ndarray]:
        """Site positions for the given joint values (forward kinematics)."""
        for chain, q in zip(self.chains, qs, strict=True):
            self.data.qpos[chain.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return [self.data.site_xpos[c.site_id].copy() for c in self.chains]
