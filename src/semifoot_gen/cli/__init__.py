"""The ``semifoot`` command: main.py (entry point and the compute commands), parser.py, args.py, atlas.py, shape.py."""
