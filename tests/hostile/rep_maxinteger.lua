-- Hostile animal file (tests/hostile.lua): one C call of 2^63 - 1 iterations.
return { x = string.rep("", math.maxinteger) }
