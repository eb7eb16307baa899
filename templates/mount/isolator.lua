-- Pneumatic vibration isolator: a 6-DOF bushing whose stiffness follows from
-- its natural frequency and the mass it carries (an air spring with a levelling
-- valve keeps its frequency, not its stiffness); the library kind `isolator`.
return {
  name = "isolator",
  component = "isolator",
  doc = "Pneumatic isolator: natural frequencies and damping ratios, vertical and horizontal.",
  params = {
    frequency_z = { "frequency", default = "1.5 Hz", range = { 0 }, open = true, doc = "vertical natural frequency" },
    frequency_xy = { "frequency", default = "1.5 Hz", range = { 0 }, open = true, doc = "horizontal natural frequency" },
    damping_ratio = { "dimensionless", default = 0.1, range = { 0, 1 }, doc = "damping ratio of each translation" },
  },
}
