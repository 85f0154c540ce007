"""The test helpers (testing.py): the textbook problems' Jacobians."""

import numpy as np

from cilia_gym.testing import DAMPED_OSCILLATOR, ROBERTSON, VAN_DER_POL, TextbookProblem, textbook_jacobian, textbook_rhs


def test_textbook_jacobians_match_central_differences_of_their_rhs():
    none = np.zeros(0)
    for problem, y in [(TextbookProblem(DAMPED_OSCILLATOR, 0.1, 2.0), np.array([0.7, -1.3])),
                       (TextbookProblem(VAN_DER_POL, 10.0, 0.0), np.array([1.5, -0.4])),
                       (TextbookProblem(ROBERTSON, 0.0, 0.0), np.array([0.8, 2e-5, 0.2]))]:
        numeric = np.empty((y.size, y.size))
        for k in range(y.size):
            d = 1e-6 * max(1.0, abs(y[k]))
            plus, minus = y.copy(), y.copy()
            plus[k] += d
            minus[k] -= d
            numeric[:, k] = (textbook_rhs(problem, none, plus, none) - textbook_rhs(problem, none, minus, none)) / (2 * d)
        scale = np.abs(numeric).max(axis=1, keepdims=True)
        assert np.max(np.abs(textbook_jacobian(problem, none, y, none) - numeric) / scale) < 1e-7, problem
