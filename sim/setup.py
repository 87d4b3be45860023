from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'hrl_search_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hrl_search maintainers',
    maintainer_email='maintainers@hrl-search.org',
    description=(
        'PyBullet burning-building world node of hrl_search: renders robot cameras,'
        ' executes moves, spreads fire, drains batteries, publishes /clock and ground'
        ' truth, and injects faults.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim = hrl_search_sim.sim_node:main',
        ],
    },
)
