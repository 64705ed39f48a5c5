"""tools/convergence.py against errors made from a known law."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tools"))
from convergence import line_reaches, power_limit  # noqa: E402

# A law e = 0.03 + 4 dp^1.5 sampled at three dp: the fit gives its limit and order back.
dps = (0.04, 0.03, 0.02)
errs = [0.03 + 4 * d ** 1.5 for d in dps]
e_inf, p = power_limit(dps, errs)
assert abs(p - 1.5) < 1e-6 and abs(e_inf - 0.03) < 1e-9, (e_inf, p)
# Drops that grow (no limit of this form), a rise, and a non-falling dp: None.
assert power_limit(dps, [0.10, 0.09, 0.07]) is None
assert power_limit(dps, [0.10, 0.11, 0.09]) is None
assert power_limit((0.02, 0.03, 0.04), errs) is None
# A line e = 0.01 + 2 dp reaches 0.05 at dp = 0.02; one that rises as dp falls never does.
assert abs(line_reaches([(d, 0.01 + 2 * d) for d in dps], 0.05) - 0.02) < 1e-12
assert line_reaches([(d, 0.1 - d) for d in dps], 0.05) is None
assert line_reaches([(d, 0.06 + d) for d in dps], 0.05) is None  # falls, but to above the target
print("convergence fits: ok")
