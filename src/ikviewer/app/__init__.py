"""The interactive application. Each file has one job:

- document side, no GL: ``state`` (AppState: skeleton, motion, pose, chain, target,
  options, the per-frame solve), ``history`` (undo/redo), ``chains`` (default chain and
  chain choices), ``playback`` (the clock, one definition of duration), ``jobs``
  (background work with cancel), ``document`` (open, save, bake: the one function that
  opens a file), ``view`` (camera, toggles, hover, drag), ``scene_view`` (``scene_for``:
  the one state -> scene mapping for the window, picking and ``ikviewer render``),
  ``layout`` (rectangles and framing), ``keymap`` (the one key table), ``settings``;
- the window: ``viewer`` (ViewerApp: lifecycle and the order of work in a frame),
  ``runner`` (hello_imgui set-up), ``actions`` (named actions), ``input`` (mouse, keys),
  ``gizmo``, ``files`` (file actions of the window), ``dialogs`` (one table of file
  dialogs), ``presenter`` (the scene on screen and the frame-time tiers), ``stats``,
  ``widgets``, ``imgui_internals`` (every use of ImGui internals), ``panels/`` (one
  function per panel);
- ``commands``: the ``view`` and ``render`` subcommands.

The document side imports no GL and no imgui-bundle; the window imports them.
"""
