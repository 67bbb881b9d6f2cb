"""A Renderer in a spawned child process, so that the calling process never imports bpy."""
from __future__ import annotations

import multiprocessing
import os
import traceback

from obman_gen.ir.scene import RenderResult, RenderScene, RenderSettings


def _serve(conn, settings: RenderSettings) -> None:
    # Blender reports every saved file on stdout; keep the parent's progress bar readable.
    os.dup2(os.open(os.devnull, os.O_WRONLY), 1)
    from obman_gen.render.cycles import Renderer  # imports bpy, in the child only

    renderer = Renderer(settings)
    try:
        while (request := conn.recv()) is not None:
            method, args = request
            try:
                conn.send(("ok", getattr(renderer, method)(*args)))
            except Exception:  # handed to the parent, which raises it
                conn.send(("error", traceback.format_exc()))
    finally:
        renderer.close()


class RenderProcess:
    """`with RenderProcess(settings) as proc: result = proc.render(scene)`. Recycle it (close and
    start a new one) every few hundred samples if resident memory grows."""

    def __init__(self, settings: RenderSettings):
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._process = ctx.Process(target=_serve, args=(child, settings), daemon=True, name="obman-render")
        self._process.start()
        child.close()

    def call(self, method: str, *args):
        """Run `Renderer.<method>(*args)` in the child and return its value."""
        self._conn.send((method, args))
        try:
            status, value = self._conn.recv()
        except (EOFError, ConnectionResetError):
            raise RuntimeError(f"render process died (exit code {self._process.exitcode})") from None
        if status == "error":
            raise RuntimeError(f"render process failed:\n{value}")
        return value

    def render(self, scene: RenderScene) -> RenderResult:
        return self.call("render", scene)

    @property
    def pid(self) -> int | None:
        """The Blender child's process id."""
        return self._process.pid

    def close(self) -> None:
        if self._process.is_alive():
            try:
                self._conn.send(None)
            except (BrokenPipeError, OSError):
                pass
            self._process.join(timeout=30)
            if self._process.is_alive():
                self._process.kill()
                self._process.join()
        self._conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
