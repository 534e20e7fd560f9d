"""Proof by simulation: imperfect units drawn within their allocated tolerances, their exact
readings through the estimator, statistics and verdicts; built on the physics and the
derivation."""
