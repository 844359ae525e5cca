"""How long does GR's block stay in the Shadow hand under random actions? The protocol of
rsa-envs-bullet/examples/cube_drop_rate.rs on gymnasium-robotics' HandManipulateBlockRotateZ-v1:
actions uniform in [-1, 1]^20 (absolute joint targets, GR's default), held for `hold` control steps
(`hold` 0: the zero action throughout, the middle of every joint range),
from GR's own reset, until the block's centre is 0.05 m (one block) below where it started or
`limit` steps pass. Prints the steps to the drop per episode and their median.

    pip install gymnasium-robotics "mujoco<3.4"     # GR 1.4 needs MuJoCo 3.x
    python3 scripts/gr_cube_drops.py [episodes] [seed] [hold ...]   # defaults 50 0 0 1 5 25
"""
import sys

import gymnasium as gym
import gymnasium_robotics
import numpy as np

LIMIT = 1000


def main():
    episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 50
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    holds = [int(h) for h in sys.argv[3:]] or [0, 1, 5, 25]
    gym.register_envs(gymnasium_robotics)
    env = gym.make("HandManipulateBlockRotateZ-v1", max_episode_steps=LIMIT + 1).unwrapped
    print("hold,episodes,median_steps_to_drop,mean_steps_to_drop,kept_to_limit")
    for hold in holds:
        rng = np.random.default_rng(seed)
        lengths = []
        for ep in range(episodes):
            env.reset(seed=seed * 100_000 + ep)
            z0 = env._utils.get_joint_qpos(env.model, env.data, "object:joint")[2]
            a = np.zeros(20)
            t = 0
            while t < LIMIT:
                if hold > 0 and t % hold == 0:
                    a = rng.uniform(-1.0, 1.0, 20)
                env.step(a)
                t += 1
                z = env._utils.get_joint_qpos(env.model, env.data, "object:joint")[2]
                if z < z0 - 0.05:
                    break
            lengths.append(t)
        kept = sum(1 for n in lengths if n >= LIMIT)
        print(f"{hold},{episodes},{np.median(lengths):.0f},{np.mean(lengths):.1f},{kept}")


if __name__ == "__main__":
    main()
