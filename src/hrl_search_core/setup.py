from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'hrl_search_core'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['buildings/*.yaml', 'data/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        # The buildings are package data (the core reads them without ament) and are
        # installed under share/ too, where ROS users and launch files look for them.
        ('share/' + PACKAGE + '/buildings', glob(PACKAGE + '/buildings/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hrl_search maintainers',
    maintainer_email='maintainers@hrl-search.org',
    description=(
        "The hrl_search decision layer as pure numpy code: building model, the paper's"
        ' leader and member MDPs, value and policy iteration, Q-learning (eq. 7 and 8) and'
        ' Q-table files. Imports neither rclpy nor pybullet.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
