"""Gymnasium environments; importing :mod:`peginhole` registers them.

- ``peginhole/Insert-v0``: 3D arm with wrist F/T sensor inserting one or two pegs (pybullet).
- ``peginhole/PlanarCompliant-v1``: planar 3-DOF series-elastic arm (pymunk).
"""

from gymnasium.envs.registration import register, registry

_ENVS = {
    "peginhole/Insert-v0": "peginhole.envs.insert:InsertEnv",
    "peginhole/PlanarCompliant-v1": "peginhole.envs.planar:PlanarCompliantEnv",
}

for _env_id, _entry_point in _ENVS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point)
