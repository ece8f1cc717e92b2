return ("x"):rep(1e7)
