"""The scenario files shipped inside the package: the paper's experiments as
scenario files, one folder per robot (``experiments/hoap3``, ``experiments/g1``).

The files are the repository's ``scenarios/experiments/`` folder, installed with
the wheel beside :mod:`wbc.models` so that their relative ``robot`` paths
(``../../../models/NAME.robot.toml``) hold in both places:

>>> import wbc.scenario
>>> sorted(wbc.scenario.experiment_files("hoap3"))[:3]
['slope', 'stability', 'stability-paper']
"""
