"""The figures (matplotlib only here): ``base`` (the one figure/save helper), ``study`` (the
parameter study's figures), ``paper`` (the paper-like Figs. 2-9), ``validation`` (the validation
over dx), ``levels`` (water levels vs experiment). Its source hash re-runs the figure jobs only."""
