"""snn-bench: Gymnasium robot environments, spiking agents and a benchmark harness.

Importing this package only registers the ``SnnBench/*`` env ids with Gymnasium, using string
entry points, so ``import snn_bench`` stays fast (no simulator, no torch). Gymnasium also finds
the ids without a prior import: ``gym.make("snn_bench:SnnBench/Hexapod-v0")``.
"""

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

NAMESPACE = "SnnBench"

_LOCOMOTION = [(task, 1000) for task in ("HalfCheetah", "Hopper", "Walker2d", "Ant")]

ENV_SPECS: list[dict] = [
    *(
        {
            "id": f"{NAMESPACE}/{task}-v0",
            "entry_point": "snn_bench.envs.locomotion:make_locomotion",
            "max_episode_steps": steps,
            "kwargs": {"task": task},
        }
        for task, steps in _LOCOMOTION
    ),
    *(
        {
            "id": f"{NAMESPACE}/ArmReach{reward.capitalize()}-v0",
            "entry_point": "snn_bench.envs.arm_reach:ArmReachEnv",
            "max_episode_steps": None,  # the env counts its own tries_per_episode (default 8)
            "kwargs": {"reward": reward},
        }
        for reward in ("dense", "sparse")
    ),
    {
        "id": f"{NAMESPACE}/Hexapod-v0",
        "entry_point": "snn_bench.envs.hexapod:HexapodEnv",
        "max_episode_steps": 1000,
    },
    {
        "id": f"{NAMESPACE}/HexapodTorque-v0",
        "entry_point": "snn_bench.envs.hexapod_torque:HexapodTorqueEnv",
        "max_episode_steps": 1000,
    },
    *(
        {
            "id": f"{NAMESPACE}/MaplessNav-{name}-v0",
            "entry_point": "snn_bench.envs.navigation:MaplessNavEnv",
            "vector_entry_point": "snn_bench.envs.navigation:MaplessNavVectorEnv",
            "max_episode_steps": steps,  # = navigation.STAGE_STEP_LIMITS / TEST_STEP_LIMIT
            "kwargs": {"world": name.lower()},
        }
        for name, steps in (
            ("Stage1", 200),
            ("Stage2", 300),
            ("Stage3", 400),
            ("Stage4", 500),
            ("Test", 1000),
        )
    ),
    {
        "id": f"{NAMESPACE}/MaplessNav-Curriculum-v0",
        "entry_point": "snn_bench.envs.navigation:MaplessNavCurriculumEnv",
        "vector_entry_point": "snn_bench.envs.navigation:MaplessNavCurriculumVectorEnv",
        "max_episode_steps": None,  # the env truncates itself: its step limit grows per episode
    },
]
"""Every env id this package registers, as keyword arguments of ``gymnasium.register``."""


def _register_all() -> None:
    for spec in ENV_SPECS:
        if spec["id"] not in registry:
            register(**spec)


_register_all()
