"""The cell's box list comes from the episode's own stream, drawn by the join."""

from step_sim.bridge.cell_boxes import box_specs, episode_items, stream_specs
from step_sim.episodes import EpisodeSpec


def test_stream_specs_are_seeded():
    a, b, c = stream_specs(7, 10), stream_specs(7, 10), stream_specs(8, 10)
    assert [s.dims for s in a] == [s.dims for s in b] != [s.dims for s in c]
    assert [s.item_id for s in a] == list(range(10))


def test_episode_items_are_the_buffer_then_the_stream_without_advancing_it():
    ep = EpisodeSpec(policy="top-face-space", buffer_size=3, seed=2).build()
    ep.reset()
    items = episode_items(ep.env, 5)
    assert [it.id for it in items] == list(range(8))
    assert items[:3] == list(ep.env.buffer)
    assert episode_items(ep.env, 5) == items  # the env's own stream did not move
    specs = box_specs(items)
    assert [s.dims for s in specs] == [tuple(it.dims) for it in items]
    assert specs[4].surfaces == items[4].surfaces
