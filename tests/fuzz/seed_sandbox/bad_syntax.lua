-- Bad animal file for tests/animal.lua: a syntax error (missing comma, line 5).
return {
  name = "syntax",
  mass = 1
  leg_length = 0.2,
}
