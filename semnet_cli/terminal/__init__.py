"""The command line's presentation: its options (each declared once), tables and progress bars.

``cli.py`` parses, calls one pipeline and prints through these; nothing here reads or
writes a file (docs/architecture.md).
"""
