-- Hostile animal file (tests/hostile.lua): catching the limit errors to go on.
while true do pcall(function() while true do end end) end
