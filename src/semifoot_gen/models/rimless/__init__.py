"""The rimless wheel (McGeer 1990) with arc-ended spokes: parameters and compiled model. The registry loads model.py (MODEL)."""
