"""The buyer's path, one room: the parts and their verdicts, the complete sheet a purchase is
made against, the calibration routes, the ways out of an infeasible request and their
limits, the designs a buyer can order and the one record each is (docs/architecture.md)."""
