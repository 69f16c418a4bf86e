"""Figures of a drive-machine run (:mod:`hymac.simulation.drive_machine`; matplotlib, Agg).

:func:`drive_run_figure` draws, for one run, the servo's following error and motor torque
against time, the servo motor's operating trajectory (speed, torque) on its peak and
continuous envelopes at the bus voltage (a PMSM; the picture sizing tools lead with), and the
constant-speed side's shaft speed against the design speed; :func:`drive_thermal_figure`
the motors' temperatures over repeated cycles and :func:`drive_energy_figure` the power flows
and bus voltages of the last cycle.  Only this module and
:mod:`hymac.simulation.plotting` import matplotlib in this package.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from hymac.pages.figures import fit_layout, legend_below

__all__ = ["drive_run_figure", "drive_thermal_figure", "drive_energy_figure"]


def _pyplot():
    """matplotlib's pyplot on the Agg backend, imported when a figure is drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(plt, fig, path) -> Path:
    """Write ``fig`` to ``path`` (PNG, 100 dpi; the folder made) and close it; returns the
    path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def drive_run_figure(run, path) -> Path:
    """Save the figure of ``run`` (:class:`~hymac.simulation.drive_machine.DriveRun`) to
    ``path`` (PNG) and return the path."""
    plt = _pyplot()

    with plt.rc_context({"axes.titlesize": 9}):
        return _draw(plt, run, path)


def _draw(plt, run, path) -> Path:
    s, m = run.series, run.machine
    t = run.time * 1e3
    fig, ax = plt.subplots(2, 2, figsize=(10.0, 6.4))
    fig.suptitle(f"{run.name}: closed loop with the drives")
    a = ax[0, 0]
    a.plot(t, s["following_error_rad"] * 1e3)
    a.set(xlabel="t [ms]", ylabel="servo following error [mrad]",
          title="servo command - servo angle")
    a.grid(True, alpha=0.3)
    a = ax[0, 1]
    a.plot(t, s["servo_motor_torque_Nm"], color="tab:blue", label="torque: servo motor")
    a.plot(t, s["constant_motor_torque_Nm"], color="tab:orange",
           label="torque: constant-speed motor")
    a.set(xlabel="t [ms]", ylabel="motor shaft torque [N m]", title="motor torques")
    a.grid(True, alpha=0.3)
    a = ax[1, 0]
    k = run.last_cycle()
    w, q = s["servo_motor_speed_rad_s"][k], s["servo_motor_torque_Nm"][k]
    a.plot(w, q, ".", ms=2, color="tab:blue", label="servo: operating points (last cycle)")
    if m.pmsm is not None:
        wmax = max(float(np.max(np.abs(w))) * 1.3, 1.0)
        ws = np.linspace(-wmax, wmax, 401)
        for sign in (1.0, -1.0):
            a.plot(ws, sign * m.pmsm.peak_envelope(ws, sign * np.sign(ws + (ws == 0))), "r-",
                   lw=1, label="servo: peak envelope" if sign > 0 else None)
            a.plot(ws, sign * m.pmsm.continuous_envelope(ws, sign * np.sign(ws + (ws == 0))),
                   "g--", lw=1, label="servo: continuous envelope" if sign > 0 else None)
        a.set_title(f"{m.pmsm.name} at {m.pmsm.bus_voltage:.0f} V bus")
    else:
        a.set_title("thesis dc servo (no envelope)")
    a.set(xlabel="servo motor speed [rad/s]", ylabel="torque [N m]")
    a.grid(True, alpha=0.3)
    a = ax[1, 1]
    a.plot(t, s["omega1_rad_s"], color="tab:orange", label="constant-speed shaft speed")
    a.axhline(m.setup.design_constant_speed, color="k", lw=0.8, ls=":",
              label="design constant speed")
    name = m.induction.name if m.induction is not None else "thesis dc shunt motor"
    a.set(xlabel="t [ms]", ylabel="w_1 [rad/s]", title=f"constant-speed side: {name}")
    a.grid(True, alpha=0.3)
    legend_below(fig, [ax[0, 1], ax[1, 0], ax[1, 1]], fontsize=8)   # entries named by panel
    fit_layout(fig)
    return _save(plt, fig, path)


def drive_thermal_figure(heating: dict, path, title: str = "") -> Path | None:
    """Winding and housing temperatures over cycles of each motor of ``heating``
    (:func:`hymac.simulation.drive_thermal.drive_heating`) against its insulation-class limit
    and its steady state (SS); None when no motor has a thermal network."""
    from hymac.simulation.drive_thermal import MotorHeating

    motors = {s: h for s, h in heating.items() if isinstance(h, MotorHeating)}
    if not motors:
        return None
    plt = _pyplot()

    with plt.rc_context({"axes.titlesize": 9}):
        fig, axes = plt.subplots(1, len(motors), figsize=(5.0 * len(motors), 4.2),
                                 squeeze=False)
        fig.suptitle(f"{title}: motor temperatures over repeated cycles" if title
                     else "motor temperatures over repeated cycles")
        for a, (side, h) in zip(axes[0], motors.items()):
            c = h.cycles
            a.plot(c, h.history.winding, label="winding")
            a.plot(c, h.history.housing, label="housing")
            a.axhline(h.history.limit, color="r", lw=1, ls="--",
                      label=f"limit {h.history.limit:.0f} degC (class "
                            f"{h.network.insulation_class})")
            if np.isfinite(h.history.steady_winding):
                a.axhline(h.history.steady_winding, color="k", lw=0.8, ls=":",
                          label=f"steady winding {h.history.steady_winding:.1f} degC")
            else:
                a.text(0.02, 0.95, "thermal runaway: no steady state", transform=a.transAxes,
                       va="top", color="r")
            a.axhline(h.history.ambient, color="0.5", lw=0.8, label="ambient")
            a.set(xlabel="cycles", ylabel="temperature [degC]",
                  title=f"{'servo' if side == 'servo' else 'constant-speed'}: {h.motor}")
            a.grid(True, alpha=0.3)
        # one legend below each panel, its own entries only (under the other panel the
        # servo's limit would read as the constant-speed motor's)
        legends = [legend_below(fig, a, fontsize=7, ncol=None if len(motors) == 1 else 3)
                   for a in axes[0]]
        fit_layout(fig)             # the title wrapped to the width, the legends below
        if len(motors) > 1:
            for leg, a in zip(legends, axes[0]):
                box = a.get_position()
                leg.set_bbox_to_anchor((0.5 * (box.x0 + box.x1), 0.0),
                                       transform=fig.transFigure)
        return _save(plt, fig, path)


def drive_energy_figure(energy, path, title: str = "") -> Path:
    """Power flows (each motor's electrical power, the mains' and the braking resistor's on
    each bus) and the bus voltages of ``energy``
    (:func:`hymac.simulation.drive_energy.drive_energy`) over its span, which the title and
    the time axis name (``energy.obtained``: the last design period, or the two-input ac
    run's last crank turn, :func:`hymac.simulation.two_input_ac_energy.turn_energy`)."""
    plt = _pyplot()

    from hymac.simulation.drive_energy import energy_columns

    cols = energy_columns(energy)
    t = cols["time_s"] * 1e3
    with plt.rc_context({"axes.titlesize": 9}):
        fig, ax = plt.subplots(2, 1, figsize=(9.0, 6.4), sharex=True)
        span = energy.obtained
        fig.suptitle(f"{title}: power flows and dc bus over {span}" if title
                     else f"power flows and dc bus over {span}")
        a = ax[0]
        for s, me in energy.motors.items():
            a.step(t, me.power, where="post", lw=1,
                   label=f"{s}: {me.motor} ({me.supply})")
        bus = "shared_bus" if energy.shared is not None else None
        for key, label in ((f"{bus}_mains_W", "shared bus: from the mains"),
                           (f"{bus}_resistor_W", "shared bus: braking resistor")) if bus else ():
            a.step(t, cols[key], where="post", lw=1, ls="--", label=label)
        if bus is None:
            for s in energy.separate:
                a.step(t, cols[f"{s}_bus_resistor_W"], where="post", lw=1, ls="--",
                       label=f"{s} bus: braking resistor")
        a.axhline(0.0, color="k", lw=0.6)
        a.set(ylabel="power [W] (> 0 drawn from the supply)",
              title="electrical power (interval means; < 0 regenerating)")
        a.grid(True, alpha=0.3)
        a = ax[1]
        for s in energy.separate:
            a.step(t, cols[f"{s}_bus_voltage_V"], where="post", lw=1, label=f"{s} drive's bus")
        if energy.shared is not None:
            a.step(t, cols["shared_bus_voltage_V"], where="post", lw=1.2, label="shared bus")
        for s, v0 in energy.rectifier_voltage.items():
            if s in energy.separate or s == "shared":
                a.axhline(v0 * energy.spec.chopper_ratio, color="r", lw=0.8, ls=":")
        a.set(xlabel=f"t from the start of {span} [ms]", ylabel="bus voltage [V]",
              title="dc-bus voltage (dotted: braking-chopper threshold)")
        if not energy.separate and energy.shared is None:
            a.text(0.5, 0.5, "no motor on a drive's dc bus", transform=a.transAxes,
                   ha="center")
        a.grid(True, alpha=0.3)
        legend_below(fig, ax, fontsize=7)
        fit_layout(fig)
        return _save(plt, fig, path)
