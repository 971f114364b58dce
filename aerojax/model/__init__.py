"""Floor 1: the structural models — wings, the typical section, presets and wing files, mode
shapes, the structural modal system (docs/theory.md §1–§4, §8).
"""
