"""Python tools of the gravity-inertial system: a flight generator with exact kinematics
(gis-stream/1 and gis-truth/1), scoring against truth and the oracle Wiener bound."""
