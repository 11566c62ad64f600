"""HOAP-3 data shared by the plant, the experiments and the tests (no heavy imports)."""

from __future__ import annotations

REST_POSTURE: dict[str, float] = {
    "WAIST_CHEST_joint": 0.0,
    "CHEST_H_PAN_joint": 0.0,
    "H_PAN_H_TILT_joint": 0.0,
    "H_TILT_H_ROLL_joint": 0.0,
    "CHEST_R_SFE_joint": 0.872665,
    "R_SFE_R_SAA_joint": -0.523599,
    "R_SAA_R_SHR_joint": -0.523599,
    "R_SHR_R_EB_joint": -1.047198,
    "R_EB_R_WR_joint": -0.523599,
    "CHEST_L_SFE_joint": 0.872665,
    "L_SFE_L_SAA_joint": 0.523599,
    "L_SAA_L_SHR_joint": 0.523599,
    "L_SHR_L_EB_joint": -1.047198,
    "L_EB_L_WR_joint": -0.523599,
    "WAIST_R_LR_joint": -0.174533,
    "R_LR_R_LAA_joint": -0.087266,
    "R_LAA_R_LFE_joint": -0.174533,
    "R_LFE_R_KN_joint": 0.349066,
    "R_KN_R_AFE_joint": -0.174533,
    "R_AFE_R_AAA_joint": 0.104720,
    "WAIST_L_LR_joint": 0.174533,
    "L_LR_L_LAA_joint": 0.087266,
    "L_LAA_L_LFE_joint": -0.174533,
    "L_LFE_L_KN_joint": 0.349066,
    "L_KN_L_AFE_joint": -0.174533,
    "L_AFE_L_AAA_joint": -0.104720,
}
"""HOAP-3 rest ("zero") posture [rad] by joint name."""

STANDING_POSTURE: dict[str, float] = {
    **REST_POSTURE,
    **{
        name: 0.0
        for name in (
            "WAIST_R_LR_joint",
            "R_LR_R_LAA_joint",
            "R_AFE_R_AAA_joint",
            "WAIST_L_LR_joint",
            "L_LR_L_LAA_joint",
            "L_AFE_L_AAA_joint",
        )
    },
}
"""The simulated runs start from the rest posture with hip yaw, hip roll and ankle roll at
zero: parallel feet flat on the ground (the rest posture rolls each sole by 1 degree
and turns the toes out by 10, which loads only two FSRs per sole and is not the
stance the walking pattern keeps)."""
