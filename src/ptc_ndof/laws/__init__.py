"""The control laws' mathematics, free of any robot or plant: the sliding surface with
artificial delay feedback (:mod:`~ptc_ndof.laws.surface`), the reaching law of Lemma 1
(:mod:`~ptc_ndof.laws.reaching`), Gaussian RBF features (:mod:`~ptc_ndof.laws.rbf`), the
per-joint Actor and Critic (:mod:`~ptc_ndof.laws.actor`, :mod:`~ptc_ndof.laws.critic`) and the
Slotine–Li passivity regressor (:mod:`~ptc_ndof.laws.regressor`, on a Pinocchio model).

Arrays in, arrays out: it imports only :mod:`ptc_ndof.errors`, :mod:`ptc_ndof.support` and
:mod:`ptc_ndof.numerics`. docs/algorithm.md gives every equation.
"""
