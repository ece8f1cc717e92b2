-- The stored gaits that do not pass yet, by animal and gait, with why:
-- tests/gaits.lua and tests/cycle.lua skip them with that reason, so the
-- skips in `make test` say how many of the twelve are still to be found
-- (README, "The stored gaits").  Example:
--   dog_large = { gallop = "re-search with the swing-clearance check not done yet" },
return {}
