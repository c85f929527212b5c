from setuptools import find_packages, setup

PACKAGE = 'tugdp_tug'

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
    description='An autonomous pushing tug for tugdp: its dynamics, radio link and loss policy.',
    license='Apache-2.0',
    entry_points={'console_scripts': ['tug = tugdp_tug.tug_node:main']},
)
