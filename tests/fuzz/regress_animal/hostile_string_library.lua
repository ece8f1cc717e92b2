-- Hostile animal file (tests/hostile.lua): the string library of the file is its own.
string.gsub = function() return "HIJACKED" end
string.upper = string.gsub
return { name = ("abc"):upper() }
