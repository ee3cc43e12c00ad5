# capture: filled in by its stage (see DESIGN.md).
