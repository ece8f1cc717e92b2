-- Bad animal file for tests/animal.lua: returns a number, not a table.
return 42
