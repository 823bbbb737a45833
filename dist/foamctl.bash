# bash completion for foamctl: its commands (asked of foamctl help, so the list cannot drift
# from the program), the global options, and the session IDs of 'foamctl list'.
_foamctl()
{
    local cur prev words cword
    _init_completion || return
    case $prev in
    --server | --token) return ;;
    --cacert)
        _filedir
        return
        ;;
    esac
    if [[ $cur == -* ]]; then
        COMPREPLY=($(compgen -W '--server --token --cacert --json --help --version' -- "$cur"))
        return
    fi
    local i cmd=""
    for ((i = 1; i < cword; i++)); do
        case ${words[i]} in
        --server | --token | --cacert) ((i++)) ;;
        -*) ;;
        *)
            cmd=${words[i]}
            break
            ;;
        esac
    done
    if [[ -z $cmd ]]; then
        local cmds
        cmds=$(foamctl help 2>/dev/null | awk '/^Commands:/{on=1;next} /^$/{on=0} on{print $1}')
        COMPREPLY=($(compgen -W "$cmds" -- "$cur"))
        return
    fi
    case $cmd in
    show | step | cancel | hist | gel | snapshot | delete | series | watch)
        local ids
        ids=$(foamctl list 2>/dev/null | awk '{print $1}' | grep -E '^s[0-9a-f]+$')
        COMPREPLY=($(compgen -W "$ids" -- "$cur"))
        ;;
    help)
        COMPREPLY=($(compgen -W "$(foamctl help 2>/dev/null | awk '/^Commands:/{on=1;next} /^$/{on=0} on{print $1}')" -- "$cur"))
        ;;
    esac
}
complete -F _foamctl foamctl
