"""The compass-like biped with semicircular feet (Fig. 1, Table I): parameters, compiled model, two-link heel-strike. The registry loads model.py (MODEL)."""
