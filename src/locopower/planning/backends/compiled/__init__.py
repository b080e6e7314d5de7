"""The compiled (numba) backend: :mod:`.backend` (fit a problem, run the kernel), :mod:`.tables`
(the kernel's input tables, built from the models' and objectives' own routines),
:mod:`.car_shapes`, and the kernel itself (:mod:`.kernel`, :mod:`.kernel_parts`), imported on
first use only. Importing this package imports no numba."""
