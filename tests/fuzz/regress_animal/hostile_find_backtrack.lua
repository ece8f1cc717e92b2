-- Hostile animal file (tests/hostile.lua): an exponential backtracking pattern.
return { x = ("a"):rep(3000):find(("a*"):rep(6) .. "b") }
