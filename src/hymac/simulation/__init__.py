"""Forward simulation of the two-input machine (thesis chapter 4): equations of motion,
a compiled fixed-step RK4 engine with a numpy twin, an adaptive scipy reference, a sympy
cross-check, studies, results and outputs."""
