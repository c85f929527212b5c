
from setuptools import find_packages, setup

PACKAGE = 'tugdp_control'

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
    maintainer='tugdp maintainers',
    maintainer_email='maintainers@tugdp.org',
    description='Guidance reference model and sliding mode controller for tugdp.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'guidance = tugdp_control.guidance_node:main',
            'smc = tugdp_control.smc_node:main',
        ],
    },
)
