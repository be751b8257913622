from shadertoy_cli.cli import main

main()
