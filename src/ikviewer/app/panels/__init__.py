"""The window's panels, each a function of the app (its state and view): ik_panel (status
and plot, target, chain, solver), playback (the timeline bar), menus, overlays (banner,
progress, controls, bone tooltip)."""
