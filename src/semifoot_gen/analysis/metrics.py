"""Gait metrics of one step of any model, from its events (analysis/simulate.py)."""

from __future__ import annotations

import math

import numpy as np

from semifoot_gen.analysis.simulate import Events


def step_geometry(model, params, ym, y0) -> tuple:
    """(step length [m], CoM dX [m], CoM dZ [m]) of the step from the post-impact state y0 to the pre-impact ym.

    Step length: the landing contact minus the start contact, along the
    ground (the model's geometry: landing_point at ym, stance_point at y0, stance frame).
    """
    p = model.vector(params)
    geo = model.geometry
    nd = model.n_dof
    Pm, Xm, Zm = model.landmark_values(np.ascontiguousarray(ym[:nd]), p)
    Pp, Xp, Zp = model.landmark_values(np.ascontiguousarray(y0[:nd]), p)
    tang = np.array([math.cos(params.gamma), -math.sin(params.gamma)])
    landing, start = Pm[model.point_index(geo.landing_point)], Pp[model.point_index(geo.stance_point)]
    return float(tang @ (landing - start)), Xm - Xp, Zm - Zp


def step_metrics(model, params, controller, impact_params, y0, ev: Events) -> dict:
    """Period, lengths, losses, energy balance and the pre-impact state of the step starting at y0.

    ev: the events of that one step (its last is the heel-strike).  Lengths
    from the model's contact landmarks (its geometry) and CoM kernels,
    all in the step's stance frame.
    """
    K = model.kernels
    nd = model.n_dof
    hs = ev.of("heel_strike")
    ym = hs.state_minus[-1]
    thm = np.ascontiguousarray(ym[:nd])
    step_length, dX, dZ = step_geometry(model, params, ym, y0)
    tang = np.array([math.cos(params.gamma), -math.sin(params.gamma)])
    # passive walkers advance along the slope; UVPDW along the level ground (gamma = 0 then)
    advance = float(tang @ np.array([dX, dZ]))
    loss = -float(ev.energy_change.sum())
    heel = -float(hs.energy_change[-1])
    inp = float(controller.energy_input(params, dX, dZ))
    pi = model.vector(impact_params)
    kin = K.energy(thm, np.ascontiguousarray(ym[nd:]), pi) - K.energy(thm, np.zeros(nd), pi)
    period = float(hs.t[-1])
    other = {k: -float(ev.of(k).energy_change.sum()) for k in model.events if k != "heel_strike"}
    return dict(period=period, step_length=step_length, speed=step_length / period,
                alpha=model.half_angle(ym, params), energy_loss=loss, com_advance=advance,
                energy_input=inp, balance_residual=inp - loss, pre_impact=ym.copy(), loss_fraction=heel / kin,
                heel_strike_loss=heel, knee_strike_loss=other.get("knee_strike", math.nan))
