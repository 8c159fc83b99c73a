"""A campaign in another engine: its worlds, its record and its name say so; PyBullet's stay
as campaigns have always stored them."""

from graspbo.experiments import CampaignSpec
from graspbo.experiments.campaign import campaign_spec_from_record, plan
from graspbo.experiments.worlds import ideal_world, world_from_record, world_record


def test_a_mujoco_campaigns_worlds_record_and_name_name_the_engine():
    spec = CampaignSpec("objects", iterations=2, n_init=3, objects=("chips_can",), mode="free",
                        reps=1, engine="mujoco")
    assert spec.campaign_name == "objects-3+2-free-mujoco"
    assert spec.record()["engine"] == "mujoco"
    assert campaign_spec_from_record(spec.record(), objects=("chips_can",)) == spec
    task = plan(spec)[0]
    assert task.world.engine == "mujoco" and task.config.engine == "mujoco"
    assert task.config.extra["world"]["engine"] == "mujoco"


def test_a_pybullet_campaign_stores_what_it_always_stored():
    spec = CampaignSpec("objects", iterations=2, n_init=3, objects=("chips_can",), mode="free")
    assert "engine" not in spec.record() and spec.campaign_name == "objects-3+2-free"
    world = ideal_world("mug", "free", seed=4)
    assert "engine" not in world_record(world)
    assert world_from_record(world_record(world), seed=4) == world
    mujoco = ideal_world("mug", "free", seed=4, engine="mujoco")
    assert world_from_record(world_record(mujoco), seed=4) == mujoco
