-- Ironless linear motor: rated figures a design script checks the assigned
-- forces against; the library kind `motor`.
return {
  name = "motor",
  component = "motor",
  doc = "Linear motor: force constant and peak force.",
  params = {
    force_constant = { "dimensionless", optional = true, doc = "force constant, N/A" },
    peak_force = { "force", required = true, range = { 0 }, open = true, doc = "peak force" },
    continuous_force = { "force", optional = true, range = { 0 }, doc = "continuous force" },
  },
}
