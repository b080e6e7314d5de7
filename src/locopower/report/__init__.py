"""The reproduction report: every study of the original work and its extensions in one HTML page.

:func:`locopower.report.builder.build_report` runs the sections of
:mod:`locopower.report.sections` (each a small module with one job), caches their outputs so a
rerun only redoes what changed, and writes ``index.html`` with every figure's data as CSV beside
it.
"""
