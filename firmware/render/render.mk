# Renderer: library sources are RENDER_SRCS (firmware/render/*.c, from the Makefile).
# Its tests live in tests/unit (test_render*, test_raster*, test_clip*), tests/golden and
# tests/fuzz; their rules are in tests/golden/golden.mk.
