"""The interactive application: state (pure python), settings, the window, CLI commands.

``ikviewer.app.state`` and ``ikviewer.app.settings`` import no GL; the window lives in
``ikviewer.app.viewer`` and imports imgui-bundle / moderngl when it is imported.
"""
