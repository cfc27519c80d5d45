# A tournament as a Kubernetes Indexed Job: one pod per shard, the shard index from
# JOB_COMPLETION_INDEX (0 … completions-1), results on a shared volume. See docs/cluster.md.
# Not run on a cluster where it was written; its command was tested locally with the index
# variable set (arena/cli/tests/it/kubernetes.rs).
#
#   kubectl create configmap arena-tournament --from-file=tournament.toml=configs/table1.toml
#   kubectl apply -f configs/cluster/kubernetes/results-pvc.yaml
#   kubectl apply -f configs/cluster/kubernetes/tournament-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/arena-shards
#   kubectl apply -f configs/cluster/kubernetes/merge-job.yaml
#
# Keep ARENA_SHARDS equal to `completions`.
apiVersion: batch/v1
kind: Job
metadata:
  name: arena-shards
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  # A failed pod is retried on its own index; a retried shard resumes its directory.
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: swarm-arena:0.1.0
          env:
            - name: ARENA_CONFIG
              value: /config/tournament.toml
            - name: ARENA_RESULTS
              value: /results/tournament
            - name: ARENA_SHARDS
              value: "4"
            - name: ARENA_JOBS
              value: "2"
          command: ["/bin/sh", "-c"]
          args:
            - exec "$ARENA_CLUSTER_DIR/run-shard.sh" "$ARENA_CONFIG" "$ARENA_RESULTS" "$ARENA_SHARDS" "$JOB_COMPLETION_INDEX" --quiet
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 4Gi
          volumeMounts:
            - name: config
              mountPath: /config
              readOnly: true
            - name: results
              mountPath: /results
      volumes:
        - name: config
          configMap:
            name: arena-tournament
        - name: results
          persistentVolumeClaim:
            claimName: arena-results
