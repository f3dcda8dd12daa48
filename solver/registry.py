"""Registries of interchangeable models: ``TABLE, register = registry()``; ``@register("name")`` adds one."""

from __future__ import annotations


def registry():
    """A fresh name -> object table and its decorator."""
    table: dict = {}

    def register(name: str):
        def deco(obj):
            table[name] = obj
            return obj
        return deco

    return table, register
