"""One speed-up run: assembling its parameters, the integrators, the manoeuvre, sampling a_max along speed."""
