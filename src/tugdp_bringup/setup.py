from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'tugdp_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/launch', sorted(glob('launch/*.launch.py'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='tugdp maintainers',
    maintainer_email='maintainers@tugdp.org',
    description='The tugdp berthing run as one launch file: every node of the graph with a scenario, then the summary.',
    license='Apache-2.0',
)
