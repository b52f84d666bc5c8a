"""The kneed biped with semicircular feet (Sec. II-C, Fig. 2): parameters, compiled model, knee-strike. The registry loads model.py (MODEL)."""
