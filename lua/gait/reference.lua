-- Power laws y = a M^b (M = body mass, kg) from Herr, Huang & McMahon (2002),
-- transcribed from data/regressions.csv and checked against the paper's Results.
--
-- "model" rows are the paper's regressions on its six virtual animals (N = 6);
-- "data" rows are the experimental regressions it compares them with.
--
-- UNITS ARE THE PAPER'S, NOT SI: a is in the units of the quantity as plotted
-- in the paper (kN/m, deg, N, J/(kg m), 1/min, percent, or 1 for a ratio).
-- gait's measures are SI (N/m, rad, Hz, fraction); multiply a reference's a by
-- `to_si` of its quantity to compare (the exponent b does not change with units).
-- se_b is the standard error of the exponent where the paper gives one; the
-- galloping cost of transport of Heglund & Taylor (1988) comes with a 95 %
-- confidence half-width instead (ci95_b).
local M = {}

-- Per quantity: what it is, the paper's units, the factor to SI, the figure.
M.quantities = {
  k_leg = { label = "leg stiffness", units = "kN/m", to_si = 1e3, si_units = "N/m",
            note = "the model's k_leg was tuned to match Farley et al.'s data "
                .. "(Materials and methods): a constraint, not a prediction" },
  k_vert = { label = "vertical stiffness", units = "kN/m", to_si = 1e3, si_units = "N/m",
             figure = "Fig. 2A" },
  touchdown_angle = { label = "limb angle from the vertical at touchdown", units = "deg",
                      to_si = math.pi / 180, si_units = "rad", figure = "Fig. 2B" },
  peak_force = { label = "peak vertical ground-reaction force", units = "N", to_si = 1,
                 si_units = "N", figure = "Fig. 2C" },
  cot = { label = "metabolic cost of transport", units = "J/(kg m)", to_si = 1,
          si_units = "J/(kg m)", figure = "Fig. 2D (trot); text (gallop)" },
  stride_frequency = { label = "stride frequency", units = "1/min", to_si = 1 / 60,
                       si_units = "Hz", figure = "Fig. 3A" },
  hind_excursion_angle = { label = "hindlimb excursion angle", units = "deg",
                           to_si = math.pi / 180, si_units = "rad", figure = "Fig. 3B" },
  fore_duty_factor = { label = "forelimb duty factor", units = "percent", to_si = 0.01,
                       si_units = "fraction", figure = "Fig. 3C" },
  force_per_weight = { label = "peak vertical force per body weight F/(Mg)", units = "1",
                       to_si = 1, si_units = "1", figure = "Fig. 3C" },
}

-- One row per regression, as in data/regressions.csv.
M.rows = {
  { "k_leg", "trot", "data", a = 0.715, b = 0.67,
    reference = "Farley et al. 1993 (constraint on the model)" },
  { "k_vert", "trot", "model", a = 3.2, b = 0.61, r2 = 0.98, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 2A" },
  { "k_vert", "trot", "data", a = 2.64, b = 0.61, se_b = 0.10, reference = "Farley et al. 1993" },
  { "touchdown_angle", "trot", "model", a = 38, b = -0.081, r2 = 0.91, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 2B" },
  { "touchdown_angle", "trot", "data", a = 34.35, b = -0.034, se_b = 0.092,
    reference = "Farley et al. 1993" },
  { "peak_force", "trot", "model", a = 24, b = 0.96, r2 = 0.99, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 2C" },
  { "peak_force", "trot", "data", a = 30.1, b = 0.97, se_b = 0.14, reference = "Farley et al. 1993" },
  { "cot", "trot", "model", a = 12, b = -0.33, r2 = 0.99, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 2D" },
  { "cot", "trot", "data", a = 10, b = -0.36, se_b = 0.09,
    reference = "Taylor et al. 1970, 1982" },
  { "stride_frequency", "gallop", "model", a = 282, b = -0.13, r2 = 0.96, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 3A" },
  { "stride_frequency", "gallop", "data", a = 269, b = -0.14, se_b = 0.01,
    reference = "Heglund et al. 1974" },
  { "hind_excursion_angle", "gallop", "model", a = 68, b = -0.06, r2 = 0.77, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 3B" },
  { "hind_excursion_angle", "gallop", "data", a = 66, b = -0.07, se_b = 0.01,
    reference = "McMahon 1975" },
  { "fore_duty_factor", "gallop", "model", a = 34, b = 0.018, r2 = 0.45, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 3C" },
  { "fore_duty_factor", "gallop", "data", a = 34, b = -0.03, se_b = 0.02,
    reference = "McMahon 1977" },
  { "force_per_weight", "gallop", "model", a = 2.2, b = 0.011, r2 = 0.43, n = 6,
    reference = "Herr, Huang & McMahon 2002, Fig. 3C" },
  { "force_per_weight", "gallop", "data", a = 2, b = 0.04, se_b = 0.03,
    reference = "McMahon 1977" },
  { "cot", "gallop", "model", a = 14, b = -0.36, r2 = 0.95, n = 6,
    reference = "Herr, Huang & McMahon 2002, Results (text)" },
  { "cot", "gallop", "data", a = 14.6, b = -0.37, ci95_b = 0.1,
    reference = "Heglund & Taylor 1988 (95 % confidence limits on the exponent)" },
}

return M
