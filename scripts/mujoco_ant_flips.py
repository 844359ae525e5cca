"""How often does MuJoCo's ant (Gymnasium's ant.xml, the model GR's AntMaze builds on) flip onto
its back under random actions? The protocol of rsa-envs-bullet/examples/ant_flip_rate.rs: actions
uniform in [-1, 1]^8 held for `hold` control steps (frame_skip 5, dt 0.01), flat floor, the ant put
back at the start after a flip (up vector's z below 0). The start is the model's qpos0 with every
hinge clamped into its range (as rsa's nominal start: ankles at the near end of [30, 70] degrees;
Gymnasium's own reset leaves them at 0, outside the range, and the limit kicks the legs at once).

    pip install "gymnasium[mujoco]"
    python3 scripts/mujoco_ant_flips.py [steps] [seed] [hold ...]   # defaults 100000 0 1 5 25
"""
import os
import sys

import gymnasium
import mujoco
import numpy as np


def main():
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    holds = [int(h) for h in sys.argv[3:]] or [1, 5, 25]
    xml = os.path.join(os.path.dirname(gymnasium.__file__), "envs/mujoco/assets/ant.xml")
    model = mujoco.MjModel.from_xml_path(xml)
    data = mujoco.MjData(model)
    torso = model.body("torso").id

    def reset():
        mujoco.mj_resetData(model, data)
        for j in range(model.njnt):
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
                adr = model.jnt_qposadr[j]
                lo, hi = model.jnt_range[j]
                data.qpos[adr] = min(max(data.qpos[adr], lo), hi)
        mujoco.mj_forward(model, data)

    print("hold,steps,flips,flips_per_100k,mean_up_z,mean_speed")
    for hold in holds:
        rng = np.random.default_rng(seed)
        reset()
        flips, up, speed = 0, 0.0, 0.0
        a = np.zeros(model.nu)
        for t in range(steps):
            if t % hold == 0:
                a = rng.uniform(-1.0, 1.0, model.nu)
            data.ctrl[:] = a
            x0 = data.xpos[torso, :2].copy()
            for _ in range(5):
                mujoco.mj_step(model, data)
            speed += np.linalg.norm(data.xpos[torso, :2] - x0) / 0.05
            up_z = data.xmat[torso].reshape(3, 3)[2, 2]
            up += up_z
            if up_z < 0.0:
                flips += 1
                reset()
        print(f"{hold},{steps},{flips},{flips * 1e5 / steps:.1f},{up / steps:.3f},{speed / steps:.3f}")


if __name__ == "__main__":
    main()
