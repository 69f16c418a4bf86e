"""The two energies a motor's "motoring" and "regenerated" can name, in the same words in a
run's printed line, ``summary.json`` and the report (session 14's audit, finding 7: the ac
run's line said "servo energy 1.395 J motoring", the shaft's, and the report's energy table
"motoring 2.578 J", the terminals').

* :data:`MECHANICAL`: ``int max(+-T w, 0) dt`` at the shaft, ``T`` the motor's torque and
  ``w`` its shaft's speed -- a drive's figures' ``energy_J``
  (:class:`~hymac.results.figures.DriveFigures`), the inverse analysis', a closed-loop run's
  turn integrals (the ac servo's at its electromagnetic torque ``k_T i_q``, its shaft's
  that less the iron loss).
* :data:`ELECTRICAL`: ``int max(+-p, 0) dt`` of the electrical power ``p`` into the motor's
  terminals (:class:`~hymac.simulation.drive_energy.MotorEnergy`'s ``motoring_J``,
  ``regenerated_J``), the mechanical energy plus the losses.
"""

__all__ = ["MECHANICAL", "ELECTRICAL"]

#: The energy at the motor's shaft. [-]
MECHANICAL = "mechanical (at the shaft)"
#: The energy at the motor's electrical terminals. [-]
ELECTRICAL = "electrical (at the terminals)"
