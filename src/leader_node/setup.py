from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'leader_node'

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
        'Leader robot node of hrl_search: tracks heartbeats, puts failed robots on'
        ' standby, assigns partitions from its leader policy and publishes the team state.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'leader = leader_node.leader:main',
        ],
    },
)
