"""Vehicle description: parameter dataclasses, sourced category defaults, spec sheets, presets, surfaces."""
