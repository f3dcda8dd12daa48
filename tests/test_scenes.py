"""Scenes as registered objects: the registry drives tank.shape, each scene answers for its own tank,
and a new tank type is one new class (no solver run beyond building particles)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver import ConfigError, config_from_dict
from solver.geometry import FLUID, WALL, build_particles
from solver.scenes import SCENES, Box, Scene, make_scene, register_scene, scene_class

TANKS = {
    "horizontal_cylinder": {"diameter": 0.3, "length": 0.2, "fill": 0.4},
    "box": {"length": 0.2, "width": 0.1, "height": 0.15, "fill": 0.6},
    "dam_break": {"length": 0.2, "width": 0.1, "height": 0.12, "column_width": 0.06, "column_height": 0.08},
}


def cfg_of(shape, dim=2, **numerics):
    return config_from_dict({"tank": {"shape": shape, **TANKS.get(shape, {})},
                             "numerics": {"dimension": dim, "spacing": 0.02 if dim == 3 else 0.01, **numerics}})


def test_built_in_scenes_are_registered_in_order():
    assert list(SCENES)[:3] == ["horizontal_cylinder", "box", "dam_break"]
    assert all(issubclass(cls, Scene) and cls.name == name for name, cls in SCENES.items())


def test_unknown_scene_names_the_known_ones():
    with pytest.raises(ConfigError, match="tank.shape: must be one of horizontal_cylinder, box, dam_break"):
        config_from_dict({"tank": {"shape": "sphere"}})
    with pytest.raises(ValueError, match=r"unknown scene 'sphere' \(known: horizontal_cylinder, box, dam_break"):
        scene_class("sphere")


def test_dam_break_checks_its_column():
    with pytest.raises(ConfigError, match="tank.column_width: the water column must fit inside the box"):
        config_from_dict({"tank": {"shape": "dam_break", "length": 0.2, "column_width": 0.3}})


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("shape", list(TANKS))
def test_each_scene_answers_for_its_tank(shape, dim):
    cfg = cfg_of(shape, dim)
    scene = make_scene(cfg)
    assert type(scene) is SCENES[shape] and scene.dimension == dim
    ps = build_particles(cfg, scene)
    fluid, wall = ps.positions[ps.kinds == FLUID], ps.positions[ps.kinds == WALL]
    assert ps.n_fluid > 0 and (scene.signed_distance(fluid) < 0).all()
    assert (scene.signed_distance(wall) >= -1e-12).all()
    # the quadrature's area vectors close (a closed surface) and point outward
    pts, vec = scene.surface_quadrature(0.25 * cfg.numerics.spacing)
    np.testing.assert_allclose(vec.sum(axis=0), 0.0, atol=1e-12)
    normal = scene.outward_normal(pts - 1e-3 * vec / np.linalg.norm(vec, axis=1, keepdims=True), 1e-6)
    assert (np.sum(normal * vec, axis=1) > 0).all()
    assert scene.default_probes().shape == (5, dim) and scene.default_gauges().shape == (3,)
    assert scene.smallest_size <= scene.characteristic_size
    assert scene.liquid_volume() > 0 and math.isfinite(scene.liquid_volume())


def test_linear_sections_come_from_the_scenes():
    from analysis.linear import natural_frequencies, tank_params

    for shape in ("horizontal_cylinder", "box"):
        cfg = cfg_of(shape)
        assert SCENES[shape].linear_section(cfg.tank) is not None
        assert tank_params(cfg).out_of_plane == make_scene(cfg).force_scale
    with pytest.raises(ValueError, match="covers horizontal_cylinder and box, not 'dam_break'"):
        natural_frequencies(cfg_of("dam_break"))


def test_a_new_tank_type_is_one_class():
    """A scene registered from outside is accepted by tank.shape, built, filled and described."""

    @register_scene("test_tall_box")
    class TallBox(Box):
        title = "tall box"

        @classmethod
        def linear_section(cls, tank):
            return None

    try:
        cfg = config_from_dict({"tank": {"shape": "test_tall_box", "length": 0.1, "height": 0.3, "fill": 0.5},
                                "numerics": {"dimension": 2}})
        scene = make_scene(cfg)
        assert isinstance(scene, TallBox) and scene.name == "test_tall_box"
        assert build_particles(cfg, scene).n_fluid == round(0.1 * 0.15 / 0.01 ** 2)
        from analysis.report import _tank_text
        assert _tank_text(cfg.to_dict()).startswith("tall box 0.1 x 0.2 x 0.3 m")
    finally:
        del SCENES["test_tall_box"]


@pytest.mark.parametrize("length", [0.105, 0.1])
def test_a_3d_cylinders_section_is_filled_as_in_2d_whatever_its_length(length):
    """The 3D cylinder's fluid lattice holds whole planes along the axis, round(L / l0) of them, centred on the
    tank; each plane holds the 2D section's particles, so the rest level does not depend on L / l0's fraction.
    (Anchored at one cap and forced to the volume L A, a tank of 10.5 l0 put the missing half plane's liquid on
    the far cap, a quarter spacing from its wall layer.)  A whole number of planes keeps the lattice from the caps."""
    from collections import Counter
    l0 = 0.01
    tank = {"shape": "horizontal_cylinder", "diameter": 0.2, "fill": 0.5, "length": length}
    numerics = {"spacing": l0, "initial_jitter": 0.0}
    cfg3 = config_from_dict({"tank": tank, "numerics": {"dimension": 3, **numerics}})
    cfg2 = config_from_dict({"tank": tank, "numerics": {"dimension": 2, **numerics}})
    ps = build_particles(cfg3, make_scene(cfg3))
    fluid, wall = ps.positions[:ps.n_fluid], ps.positions[ps.n_fluid:ps.n_fluid + ps.n_wall]
    planes = Counter(np.round(fluid[:, 0] / l0, 6))
    n = round(length / l0)
    assert len(planes) == n
    xs = np.array(sorted(planes)) * l0
    np.testing.assert_allclose(xs, -xs[::-1], atol=1e-12)          # centred on the tank
    if n == length / l0:
        assert xs[0] == pytest.approx(-0.5 * length + 0.5 * l0, abs=1e-12)
    section = build_particles(cfg2, make_scene(cfg2)).n_fluid
    assert set(planes.values()) == {section}
    from scipy.spatial import cKDTree
    assert cKDTree(wall).query(fluid)[0].min() > 0.4 * l0          # no fluid on the caps' wall layer
