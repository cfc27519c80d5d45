# Merges the shards of kubernetes/tournament-job.yaml into /results/tournament/merged and writes
# its report; apply it once that job is complete. See docs/cluster.md.
apiVersion: batch/v1
kind: Job
metadata:
  name: arena-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: swarm-arena:0.1.0
          env:
            - name: ARENA_RESULTS
              value: /results/tournament
            - name: ARENA_SHARDS
              value: "4"
          command: ["/bin/sh", "-c"]
          args:
            - exec "$ARENA_CLUSTER_DIR/merge-shards.sh" "$ARENA_RESULTS" "$ARENA_SHARDS"
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: arena-results
