from setuptools import find_packages, setup

PACKAGE = 'hrl_search_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='hrl_search maintainers',
    maintainer_email='maintainers@hrl-search.org',
    description=(
        'ROS-side helpers shared by the hrl_search nodes: the QoS profiles (defined once),'
        " time conversion, the nodes' --help and their main() runner."),
    license='Apache-2.0',
)
