"""Report sections, one module each, in the order of ``builder.SECTION_MODULES``.

Each module defines ``KEY``, ``TITLE``, ``params(settings) -> dict`` and
``run(writer, settings) -> None`` (and ``DEPENDS`` when it reads an earlier section's CSVs).
"""
