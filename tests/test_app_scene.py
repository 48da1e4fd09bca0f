"""The one GL-free scene description of a state (``scene_for``), used by the window, by
picking and by ``ikviewer render``."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from ikviewer.app.document import state_from_files
from ikviewer.app.scene_view import ball_radius, bone_radius, scene_for
from ikviewer.app.view import ViewState


def test_the_scene_module_imports_without_any_gl_package():
    code = (
        "import sys, ikviewer.render.scene, ikviewer.app.scene_view\n"
        "print(','.join(m for m in ('moderngl', 'glcontext', 'imgui_bundle') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_the_scene_shows_the_state(default_asf):
    st = state_from_files(default_asf)
    sc = scene_for(st)
    assert np.array_equal(sc.ends, st.fk.ends)
    assert np.array_equal(sc.target, st.target) and sc.end_effector == st.end_bone
    assert sc.chain_mask.sum() == len(st.chain)


def test_picking_uses_the_radius_the_scene_is_drawn_with(default_asf):
    st = state_from_files(default_asf)
    assert scene_for(st).radius() == bone_radius(st)
    assert ball_radius(st) > bone_radius(st)


def test_a_view_without_the_ball_draws_neither_ball_nor_effector(default_asf):
    st = state_from_files(default_asf)
    sc = scene_for(st, ViewState(show_target=False, show_chain=False))
    assert sc.target is None and sc.end_effector is None and not sc.chain_mask.any()


def test_a_hovered_bone_is_highlighted(default_asf):
    st = state_from_files(default_asf)
    assert scene_for(st, ViewState(hover_bone=3)).hovered == 3
