"""Computer control of the hybrid machine (thesis chapter 5): sampling rate from the
command's harmonics (5.2.1), master/servo coordination (5.2.2), the controller's converters
(5.2.3, 5.3, 6.4.2), the sampled-data servo loop with the counter and command update latch
(5.3-5.4), command motion tuning (5.5) and its robust successor, and electronic cam tables
for today's drives."""
