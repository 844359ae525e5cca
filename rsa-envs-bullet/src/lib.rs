//! rsa-envs-bullet: the tasks of the paper on Debian's Bullet, through a small C++ shim.
