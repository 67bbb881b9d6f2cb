"""Rendering with Blender's Cycles. bpy is imported only by obman_gen.render.cycles, which only worker
processes import (obman_gen.render.worker spawns one)."""
