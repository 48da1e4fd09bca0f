"""The runner's set-up: hello_imgui's parameters for the viewer's window, and the EGL
hand-over a window needs after an offscreen render in the same process."""

from __future__ import annotations

#: frames a second while nothing moves (the window idles: ``ViewerApp`` turns idling on
#: when ``presenter.nothing_moves``); any input wakes it at once. hello_imgui's 9 kept
#: ~13 % of a core busy on software GL redrawing a still scene
IDLE_FPS = 1.0


def runner_params(app):
    from imgui_bundle import hello_imgui

    rp = hello_imgui.RunnerParams()
    rp.app_window_params.window_title = app.title
    rp.app_window_params.window_geometry.size = (int(app.size[0]), int(app.size[1]))
    rp.app_window_params.restore_previous_geometry = False
    rp.imgui_window_params.default_imgui_window_type = (
        hello_imgui.DefaultImGuiWindowType.no_default_window
    )
    rp.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
    rp.fps_idling.enable_idling = False
    rp.fps_idling.vsync_to_monitor = False
    rp.fps_idling.fps_idle = IDLE_FPS
    ini = app.settings.usable_imgui_ini()  # a bad or odd file is set aside
    if app.settings.notices:
        app.state.report_error(app.settings.banner(app.state.error))
    try:
        if ini is None:
            raise OSError("no usable imgui.ini")
        ini.parent.mkdir(parents=True, exist_ok=True)
        rp.ini_folder_type = hello_imgui.IniFolderType.absolute_path
        rp.ini_filename = str(ini)
        rp.ini_filename_use_app_window_title = False
    except OSError:
        rp.ini_disable = True
    cb = rp.callbacks
    cb.post_init = app.post_init
    cb.pre_new_frame = app.pre_new_frame
    cb.show_gui = app.show_gui
    cb.custom_background = app.draw_background
    cb.before_exit = app.before_exit
    return rp


def release_current_egl_context() -> None:
    """Un-bind an EGL context current on this thread (an offscreen render done earlier in
    the process): with libglvnd, a thread holding a current EGL context cannot make the
    window's GLX context current (X error BadAccess in X_GLXMakeCurrent). An offscreen
    context stays valid; make it current again (``with ctx:``) before using it."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("EGL")
    if not name:
        return
    try:
        egl = ctypes.CDLL(name)
        egl.eglGetCurrentContext.restype = ctypes.c_void_p
        egl.eglGetCurrentDisplay.restype = ctypes.c_void_p
        egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        if egl.eglGetCurrentContext():
            egl.eglMakeCurrent(egl.eglGetCurrentDisplay(), None, None, None)
    except (OSError, AttributeError):
        return
