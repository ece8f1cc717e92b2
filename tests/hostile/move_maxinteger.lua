-- Hostile animal file (tests/hostile.lua): one C call moving 2^63 - 2 elements.
return { x = table.move({}, 1, math.maxinteger - 1, 2, {}) }
