"""The simplest walking model (Garcia et al. 1998) with feet of radius R: parameters, compiled model, leading-order heel-strike. The registry loads model.py (MODEL)."""
